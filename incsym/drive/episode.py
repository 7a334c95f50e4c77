"""One episode: its draws, and one car driven through it by its controller in SUMO.

`draw_episode` draws everything both cars of episode i share, from the
episode's own seed (`episode_seed`): the perception draws of every tree
(`incsym.sim.simulate.draw_world`, the draw `compare` uses), the light's
position in its cycle when the simulation starts, and SUMO's seed (which
draws the crossing flows). The ground truth of the event tree then comes
from SUMO's world (`truth_of`): the junction's sign, or the colour the light
shows the approach when a car at the speed limit would reach the line.

`drive_episode` runs one system's car through the episode in one SUMO
simulation (libsumo in this process, or TraCI): each step it reads the car's
distance to the line, and when the car's object enters a new cell (or a
stationary action has been carried out) the controller answers the
perception of that cell (`incsym.sim.simulate.Simulator`: the same
perception model and guarantee checks as `compare`); between answers the
last action's command holds (`incsym.drive.lowlevel`).

Static world (until the dynamic levels of issue 18 drive the perception):
knowledge only refines, so the light's colour the car learns is its colour
at the car's arrival; when that is green the light holds green until the car
has passed (a changing colour would need a dynamic level), and a car that
stopped at red goes when its low-level controller sees green.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import random
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from incsym.drive import lowlevel, sumo
from incsym.drive.metrics import Occupancy, Run
from incsym.drive.network import EGO, Network
from incsym.drive.world import STOP_JUNCTIONS, Command, DriveWorld
from incsym.errors import ControllerFault, ScenarioError
from incsym.sim.simulate import Simulator, World, draw_world

#: A car stopped within this many metres of the line has stopped at it.
STOP_ZONE = 5.0
#: Policies for a perception the spec's assumptions forbid (issue 19 adds hold and
#: fallback): `error` ends the run with no answer.
ON_VIOLATION = ("error",)


@dataclass(frozen=True)
class EpisodeDraw:
    """What both cars of one episode share."""

    index: int
    world: World  # the perception draws, with the ground truth from SUMO's world
    offset: float  # s into the light's program when the simulation starts
    sumo_seed: int
    arrival: float  # s: when a car at the speed limit reaches the line
    hold_from: float | None  # s: green at the arrival: the light holds green from then on


def episode_seed(seed: int, episode: int) -> int:
    """The seed of episode `episode` of a run with `seed` (64 bits of SHA-256)."""
    digest = hashlib.sha256(f"incsym-drive/{seed}/{episode}".encode()).digest()
    return int.from_bytes(digest[:8], "big")


def draw_episode(dw: DriveWorld, net: Network, episode: int, seed: int | None = None
                 ) -> EpisodeDraw:
    """Episode `episode`'s shared draws, from `episode_seed(seed, episode)`."""
    rng = random.Random(episode_seed(dw.seed if seed is None else seed, episode))
    world = draw_world(dw.scenario, rng)
    j = dw.junction
    offset = rng.random() * j.cycle if j.program else 0.0
    sumo_seed = rng.randrange(1, 2**31 - 1)
    arrival = dw.depart + net.approach_length / dw.road.speed_limit
    truth = dict(world.truth)
    hold_from = None
    if j.program:
        colour = j.colour_at(offset + arrival)
        truth[dw.event] = j.colours[colour]
        if colour == "green":
            hold_from = arrival - _into_phase(dw, offset + arrival)
    else:
        assert j.sign is not None
        truth[dw.event] = j.sign
    return EpisodeDraw(episode, replace(world, truth=truth), offset, sumo_seed, arrival,
                       hold_from)


def _into_phase(dw: DriveWorld, t: float) -> float:
    """Seconds since the phase that is on `t` seconds into the program began."""
    t %= dw.junction.cycle
    for p in dw.junction.program:
        if t < p.duration:
            return t
        t -= p.duration
    return t


def sumo_args(dw: DriveWorld, net: Network, sumo_seed: int, log: Path) -> list[str]:
    """SUMO's command line for one run (without the program name)."""
    return ["-n", str(net.net), "-r", str(net.routes), "--step-length", f"{dw.step_length:g}",
            "--seed", str(sumo_seed), "--no-step-log", "true", "--no-warnings", "true",
            "--xml-validation", "never", "--collision.action", "warn",
            "--collision.check-junctions", "true", "--collision.mingap-factor", "0",
            "--error-log", str(log), "--begin", "0"]


class _Foes:
    """The crossing cars, their conflict-zone occupancy and their predicted arrival."""

    def __init__(self, dw: DriveWorld, net: Network) -> None:
        self.dw = dw
        self.net = net
        self.origin = {f"{f.origin}{i}": f.origin for i, f in enumerate(dw.traffic)}
        self.zones = {c.origin: Occupancy() for c in net.conflicts}
        self.now: dict[str, list[tuple[float, float, float]]] = {}  # origin -> (d, v, len)

    def update(self, api: Any, t: float, ids: list[str]) -> None:
        w = self.dw.road.lane_width
        self.now = {c.origin: [] for c in self.net.conflicts}
        for vid in ids:
            origin = self.origin.get(vid.rsplit(".", 1)[0])
            if origin is None or origin not in self.zones:
                continue
            c = next(c for c in self.net.conflicts if c.origin == origin)
            _, py = api.vehicle.getPosition(vid)
            d = (c.y - w / 2 - py) if origin == "south" else (py - c.y - w / 2)
            length = api.vehicle.getLength(vid)
            self.zones[origin].update(vid, t, d, w + length)
            if d + w + length > 0:
                self.now[origin].append((d, api.vehicle.getSpeed(vid), length))

    def ego(self, t: float, x: float, length: float) -> None:
        w = self.dw.road.lane_width
        for c in self.net.conflicts:
            self.zones[c.origin].update(EGO, t, x + c.ego_s - w / 2, w + length)

    def conflict(self, x: float, v: float, accel: float, vmax: float, length: float) -> bool:
        """Whether a crossing car comes within the junction's gap of the car's passage.

        The car's passage: from `x` metres before the line at speed `v`,
        accelerating at `accel` up to `vmax`; each crossing car keeps its speed.
        """
        w = self.dw.road.lane_width
        gap = self.dw.junction.gap
        for c in self.net.conflicts:
            d_in = x + c.ego_s - w / 2
            if d_in + w + length <= 0:
                continue  # already past this lane
            e_in = lowlevel.travel_time(d_in, v, accel, vmax)
            e_out = lowlevel.travel_time(d_in + w + length, v, accel, vmax)
            for d, fv, flen in self.now.get(c.origin, []):
                if d <= 0:
                    f_in, f_out = 0.0, (d + w + flen) / max(fv, 0.1)
                elif fv < lowlevel.HALTING:
                    continue  # standing before the zone
                else:
                    f_in, f_out = d / fv, (d + w + flen) / fv
                if e_in - gap < f_out and f_in < e_out + gap:
                    return True
        return False

    def min_gap(self) -> float | None:
        gaps = [g for z in self.zones.values() for g in z.gaps(EGO)]
        return min(gaps) if gaps else None


def drive_episode(dw: DriveWorld, net: Network, sim: Simulator, draw: EpisodeDraw,
                  backend: sumo.Backend = "libsumo", keep_trace: bool = False,
                  on_violation: str = "error", folder: Path | None = None) -> Run:
    """Drive `sim`'s controller through episode `draw` in SUMO; never raises for the run's
    own failures (they are its outcome)."""
    assert on_violation in ON_VIOLATION
    system = str(sim.gr1.variant)
    run = Run(draw.index, system, dict(draw.world.truth))
    if net.error:
        run.outcome, run.reason = "sumo_error", net.error
        return run
    api = sumo.api(backend)
    log = (folder or net.folder) / f"sumo-{system}-{draw.index}.log"
    args = sumo_args(dw, net, draw.sumo_seed, log)
    try:
        if backend == "traci":
            api.start([str(sumo.tool("sumo")), *args])
        else:
            api.start(["sumo", *args])
    except Exception as exc:  # libsumo raises its own error types
        run.outcome, run.reason = "sumo_error", f"SUMO did not start: {_why(exc, log)}"
        return run
    try:
        _Loop(dw, net, sim, draw, api, run, keep_trace).drive()
    except _Stop:
        pass
    except (ScenarioError, ControllerFault) as exc:
        run.outcome, run.reason = "no_answer", str(exc)
    except Exception as exc:
        if type(exc).__module__.split(".")[0] not in ("libsumo", "traci"):
            raise
        run.outcome, run.reason = "sumo_error", f"SUMO failed: {_why(exc, log)}"
    finally:
        with contextlib.suppress(Exception):  # a simulation that failed may not close cleanly
            api.close()
    return run


def _why(exc: Exception, log: Path) -> str:
    text = str(exc).strip() or type(exc).__name__
    try:
        errors = [ln.strip() for ln in log.read_text(encoding="utf-8").splitlines()
                  if ln.startswith("Error")]
    except OSError:
        errors = []
    return "; ".join([text, *errors[:2]])


class _Stop(Exception):
    """The run is over (its outcome is set)."""


class _Loop:
    """The closed loop of one run: SUMO state -> perception -> controller -> command."""

    def __init__(self, dw: DriveWorld, net: Network, sim: Simulator, draw: EpisodeDraw,
                 api: Any, run: Run, keep_trace: bool) -> None:
        self.dw, self.net, self.sim, self.draw, self.api, self.run = dw, net, sim, draw, api, run
        self.keep_trace = keep_trace
        self.dt = dw.step_length
        self.accel, self.max_decel = dw.limits(draw.world.truth)
        self.foes = _Foes(dw, net)
        self.placement = dw.scenario.placement
        self.trees = [t.name for t in dw.scenario.spec.trees]
        self.pos = -1
        self.env: tuple[int, ...] = ()
        self.mem: tuple[int, ...] = ()
        self.knowledge = ""
        self.action = ""
        self.cmd: Command | None = None
        self.hold_speed = dw.road.speed_limit
        self.released = False  # the car may cross the line (a stop there is done)
        self.stopping = False  # an if_conflict stop is under way
        self.still_since: float | None = None  # stood still at the line since
        self.stopped_at_line = False  # a full stop within STOP_ZONE happened
        self.next_stationary = -math.inf  # earliest time of the next stationary step
        self.crossed = False
        self.cleared_at: float | None = None
        self.last_a: float | None = None
        self.colliders: set[str] = set()
        self.held = False

    # --- the loop ---------------------------------------------------------------------
    def drive(self) -> None:
        api, dw, run = self.api, self.dw, self.run
        self._start_light()
        depart = dw.depart
        x0 = odo0 = 0.0
        started = False
        tail = max(dw.conflict_gap, dw.junction.gap) + 2.0
        while True:
            api.simulationStep()
            run.steps += 1
            t = round(api.simulation.getTime(), 6)
            ids = list(api.vehicle.getIDList())
            if not started:
                if EGO not in ids:
                    if t > depart + 5.0:
                        self._fail("sumo_error", "SUMO could not insert the car")
                    continue
                started = True
                self._setup_car()
                x0 = self.net.approach_length - api.vehicle.getLanePosition(EGO)
                odo0 = api.vehicle.getDistance(EGO)
                self._decide(t, x0, initial=True)
            if EGO not in ids:
                if self.cleared_at is not None:
                    break
                self._fail("sumo_error", f"SUMO removed the car at t={t:g} s")
            if EGO in api.simulation.getStartingTeleportIDList():
                self._fail("sumo_error", f"SUMO teleported the car at t={t:g} s")
            x = x0 - (api.vehicle.getDistance(EGO) - odo0)
            v = api.vehicle.getSpeed(EGO)
            a = api.vehicle.getAcceleration(EGO)
            self._collisions(api)
            self.foes.update(api, t, ids)
            self.foes.ego(t, x, dw.vehicle.length)
            self._measure(t, x, v, a)
            if not self.crossed and x < 0:
                self._cross()
            if self.cleared_at is None and x <= -(self.net.junction_length + dw.vehicle.length):
                self.cleared_at = t
                run.time_to_pass = round(t - depart, 6)
            self._decide(t, x)
            self._hold_light(t)
            api.vehicle.setSpeed(EGO, self._command(t, x, v))
            if self.keep_trace:
                run.trace.append((t, x, v, a, self.knowledge, self.action))
            if self.cleared_at is not None and t >= self.cleared_at + tail:
                break
            if t >= depart + dw.max_time:
                if self.cleared_at is None:
                    self._fail("timeout", f"the car had not passed the junction after "
                               f"{dw.max_time:g} s (drive.max_time)")
                break
        gap = self.foes.min_gap()
        run.min_gap = None if gap is None else round(gap, 6)
        run.conflict = gap is not None and gap < dw.conflict_gap

    def _fail(self, outcome: str, reason: str) -> None:
        self.run.outcome, self.run.reason = outcome, reason
        raise _Stop

    def _setup_car(self) -> None:
        v = self.api.vehicle
        v.setSpeedMode(EGO, lowlevel.SPEED_MODE)
        v.setLaneChangeMode(EGO, 0)
        v.setAccel(EGO, self.accel)
        v.setDecel(EGO, self.max_decel)
        v.setEmergencyDecel(EGO, self.max_decel)

    def _collisions(self, api: Any) -> None:
        for c in api.simulation.getCollisions():
            if EGO in (c.collider, c.victim):
                other = c.victim if c.collider == EGO else c.collider
                self.colliders.add(other)
        self.run.collisions = len(self.colliders)

    def _measure(self, t: float, x: float, v: float, a: float) -> None:
        run = self.run
        if not self.crossed:
            run.peak_decel = max(run.peak_decel, -a)
            if self.last_a is not None:
                # braking jerk: how fast the deceleration grows (a braking onset)
                run.peak_jerk = max(run.peak_jerk, (self.last_a - a) / self.dt)
            if v < lowlevel.HALTING:
                run.wait = round(run.wait + self.dt, 6)
                if x <= STOP_ZONE:
                    self.stopped_at_line = True
                    if self.still_since is None:
                        self.still_since = t
            else:
                self.still_since = None
        self.last_a = a

    def _cross(self) -> None:
        self.crossed = True
        self.released = True
        net, run, j = self.net, self.run, self.dw.junction
        if net.tls is not None:
            state = self.api.trafficlight.getRedYellowGreenState(net.tls)
            lamp = state[net.approach_links[0]].lower()
            run.crossed_on = {"g": "green", "y": "yellow", "r": "red"}.get(lamp, lamp)
            run.red_violation = run.crossed_on == "red"
            if self.held:
                self.api.trafficlight.setPhaseDuration(net.tls, 0.0)
        if j.type in STOP_JUNCTIONS and not self.stopped_at_line:
            run.stop_violation = True

    # --- the light --------------------------------------------------------------------
    def _start_light(self) -> None:
        tls, j = self.net.tls, self.dw.junction
        if tls is None:
            return
        t = self.draw.offset % j.cycle
        for i, p in enumerate(j.program):
            if t < p.duration:
                self.api.trafficlight.setPhase(tls, i)
                self.api.trafficlight.setPhaseDuration(tls, p.duration - t)
                return
            t -= p.duration

    def _hold_light(self, t: float) -> None:
        """Static world: a light green at the car's arrival stays green until it passed."""
        tls, start = self.net.tls, self.draw.hold_from
        if tls is None or start is None or self.crossed or t < start - 1e-9:
            return
        api = self.api
        if api.trafficlight.getNextSwitch(tls) - t < 1.5 * self.dt:
            api.trafficlight.setPhaseDuration(tls, 3600.0)
            self.held = True

    # --- the controller ---------------------------------------------------------------
    def _decide(self, t: float, x: float, initial: bool = False) -> None:
        """Step the controller for every cell the car's object entered, or after a
        stationary action has been carried out."""
        sim, dw = self.sim, self.dw
        n = len(dw.cells)
        if initial:
            self.pos = min(dw.position(x), n - 1)
            self._answer(x, None)
            return
        new = dw.position(x)
        while self.pos < min(new, n - 1):
            self.pos += 1
            self._answer(x, (self.env, self.mem))
        if new >= n or sim.moving(self.mem) or not self.released or \
                t < self.next_stationary:
            return
        # a stationary action (a stop at the line) is carried out: the abstraction's next step
        self._answer(x, (self.env, self.mem))
        self.next_stationary = t + max(dw.junction.full_stop, self.dt)

    def _answer(self, x: float, before: tuple[tuple[int, ...], tuple[int, ...]] | None) -> None:
        sim, run = self.sim, self.run
        positions = {tree: self.pos - self.placement.get(tree, 0) for tree in self.trees}
        # the world's state at this decision (a scenario's dynamics; else its first state)
        # and the dwell counters from the previous perception
        env = sim.perceive_at(self.draw.world, positions, None, run.decisions,
                              before[0] if before is not None else None)
        # the run-time monitor's place (issue 19): the perception is checked against the
        # assumptions before the controller steps; policy `error` ends the run
        mem = sim.react(before, env, self.draw.index, run.decisions, self.draw.world)
        run.decisions += 1
        self.env, self.mem = env, mem
        acts = sim.actions_of(mem)
        self.action = "+".join(acts) or "-"
        node = sim.event_knowledge(env)
        self.knowledge = node or ""
        if node is not None and run.first_cell is None:
            cell = self.dw.cells[self.pos]
            run.first_cell, run.s_cells = cell.name, cell.distance
            run.s_m = round(max(x, 0.0), 6)
            run.chosen = self.action
        cmd = self._combine(acts)
        if cmd != self.cmd:
            if cmd.stop is not None and (self.cmd is None or self.cmd.stop is None):
                self.hold_speed = self.api.vehicle.getSpeed(EGO)
            self.cmd = cmd
            self.stopping = cmd.stop == "line"

    def _combine(self, acts: list[str]) -> Command:
        """One command for the true actions: the lowest speed, the strongest stop."""
        cmds = [self.dw.actions[a] for a in acts]
        if len(cmds) == 1:
            return cmds[0]
        if not cmds:
            return Command("-", None, self.dw.vehicle.comfort_decel, None)
        speeds = [c.speed for c in cmds if c.speed is not None]
        stop = "line" if any(c.stop == "line" for c in cmds) else \
            "if_conflict" if any(c.stop for c in cmds) else None
        return Command("+".join(acts), min(speeds) if speeds else None,
                       max(c.decel for c in cmds), stop)

    # --- the command ------------------------------------------------------------------
    def _command(self, t: float, x: float, v: float) -> float:
        """The speed for the next step."""
        dw, cmd, dt, accel = self.dw, self.cmd, self.dt, self.accel
        limit = dw.road.speed_limit
        if self.crossed or cmd is None:
            return lowlevel.cruise(v, limit, dw.vehicle.comfort_decel, accel, dt)
        target = cmd.speed if cmd.speed is not None else limit
        if self.released:  # the stop at this line is done: a stop action goes on at the limit
            return lowlevel.cruise(v, limit if cmd.stop else target, cmd.decel, accel, dt)
        if cmd.stop is None:
            return lowlevel.cruise(v, target, cmd.decel, accel, dt)
        if cmd.stop == "if_conflict" and not self.stopping:
            if x <= 0 or not self.foes.conflict(x, v, accel, target, dw.vehicle.length):
                return lowlevel.cruise(v, target, cmd.decel, accel, dt)
            self.stopping = True  # a crossing car would come too close: stop at the line
        if self._release(t, x, v):
            self.released = True
            return lowlevel.cruise(v, limit, cmd.decel, accel, dt)
        approach = cmd.speed if cmd.speed is not None else self.hold_speed
        return lowlevel.stop_at(v, x, approach, cmd.decel, self.max_decel, accel, dt)

    def _release(self, t: float, x: float, v: float) -> bool:
        """Whether a car stopped at the line may go on (the junction's rule and the gap)."""
        j = self.dw.junction
        if self.still_since is None or x > STOP_ZONE or v >= lowlevel.HALTING:
            return False
        if j.type in STOP_JUNCTIONS and t - self.still_since < j.full_stop - 1e-9:
            return False
        if self.net.tls is not None:
            state = self.api.trafficlight.getRedYellowGreenState(self.net.tls)
            if state[self.net.approach_links[0]] not in "Gg":
                return False
        return not self.foes.conflict(x, v, self.accel, self.dw.road.speed_limit,
                                      self.dw.vehicle.length)


def run_pair(dw: DriveWorld, net: Network, sims: dict[str, Simulator], episode: int,
             backend: sumo.Backend = "libsumo", keep_trace: bool = False,
             seed: int | None = None,
             progress: Callable[[int], None] | None = None) -> dict[str, Run]:
    """Both systems' runs of episode `episode` (the same draws)."""
    draw = draw_episode(dw, net, episode, seed)
    out = {v: drive_episode(dw, net, sim, draw, backend, keep_trace) for v, sim in sims.items()}
    if progress is not None:
        progress(1)
    return out
