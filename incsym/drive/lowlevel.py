"""The car's low-level controller: from an action's command to the speed of the next step.

The synthesized controller chooses an action when the car enters a new cell;
this layer carries it out every SUMO step, as the paper leaves maneuvers to
low-level controllers. SUMO's own safety logic is switched off for the car
(`SPEED_MODE`), so nothing but this layer brakes it:

* cruise: reach the command's speed, accelerating at the car's limit or
  slowing down at the command's deceleration;
* stop at the line: hold the approach speed until the braking distance at
  the command's deceleration (never more than the car's limit) reaches the
  stopping point `STOP_MARGIN` metres before the line, then brake with the
  constant deceleration that ends there (capped at the car's limit: if even
  that is not enough, the car overshoots and the run shows it);
* the release (when a stopped car may go) and the gap check at the junction
  are decided by the episode (`incsym.drive.episode`).

References: Kamale, Haesaert, Vasile, "Cautious Planning with Incremental
Symbolic Perception", ICRA 2023, Sec. V-B (maneuvers executed by low-level
controllers).
"""

from __future__ import annotations

import math

#: SUMO speed mode of the car: bit 1 (regard the maximum acceleration) and bit 2 (the
#: maximum deceleration) keep the physics; bit 0 (safe speed to a leader), bit 3 (right of
#: way at junctions) and bit 4 (brake for a red light) are off, and bit 5 (disregard the
#: right of way of cars already in the junction) is on: SUMO never brakes for the car.
SPEED_MODE = 0b100110
#: The car stops this many metres before the stop line.
STOP_MARGIN = 1.0
#: A car slower than this stands still (SUMO's halting speed).
HALTING = 0.1
#: A car stopped for a stop far from the line creeps on at this speed.
CREEP = 2.0


def cruise(v: float, target: float, decel: float, accel: float, dt: float) -> float:
    """The next speed when driving at `target` (m/s)."""
    if v > target:
        return max(target, v - decel * dt)
    return min(target, v + accel * dt)


def stop_at(v: float, x: float, approach: float, decel: float, max_decel: float, accel: float,
            dt: float) -> float:
    """The next speed when stopping `STOP_MARGIN` metres before a line `x` metres ahead.

    `approach` is the speed to hold until braking begins, `decel` the
    deceleration the maneuver plans with and `max_decel` the car's limit.
    """
    room = x - STOP_MARGIN
    b = min(decel, max_decel)
    if room <= v * dt or room <= 0.05:
        return max(0.0, v - max_decel * dt)  # at the stopping point: stand still
    need = v * v / (2.0 * room)
    if need >= b:
        return max(0.0, v - min(need, max_decel) * dt)
    target = max(approach, CREEP) if v < CREEP else approach
    nxt = cruise(v, target, b, accel, dt)
    # never faster than the speed from which `b` still stops at the stopping point
    return min(nxt, math.sqrt(2.0 * b * max(room - nxt * dt, 0.0)))


def travel_time(d: float, v0: float, accel: float, vmax: float) -> float:
    """Seconds to cover `d` metres from speed `v0`, accelerating at `accel` up to `vmax`."""
    if d <= 0:
        return 0.0
    v0 = min(v0, vmax)
    if accel <= 0 or v0 >= vmax:
        return d / max(v0, 1e-6)
    d_acc = (vmax * vmax - v0 * v0) / (2.0 * accel)
    if d <= d_acc:
        return (math.sqrt(v0 * v0 + 2.0 * accel * d) - v0) / accel
    return (vmax - v0) / accel + (d - d_acc) / vmax
