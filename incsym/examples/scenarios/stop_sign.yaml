# yaml-language-server: $schema=../schemas/scenario.schema.json
# Case study I (Kamale, Haesaert, Vasile, ICRA 2023, Sec. V-A): a fully observable
# road with one stop sign. Perception is deterministic, as in the paper: the
# sign's presence is perceived 5 cells ahead, its colour at 4, its shape at 3 and
# the exact sign from 2 cells on (the spec's resolution table; no resolution
# probabilities are given, so every level is resolved where the spec allows).
# The baseline perceives only the exact stop sign, from 2 cells on.
name: stop_sign
description: Case study I in a world of one stop sign, fully observable; the baseline sees only the exact sign.
spec: ../specs/stop_sign.yaml
event: sign
trials: 100
seed: 2023
ground_truth:
  sign: {stop_sign: 1.0}
# SUMO (`incsym drive`): a two-way stop (the approach stops, the crossing road has
# priority and carries traffic from both sides), 50 km/h, 20 m cells. Attention,
# slowing down and preparing to stop lower the speed step by step; at the line
# the car stops for at least 1 s and goes when no crossing car comes within 3 s.
drive:
  cell_length: 20
  road: {approach: 180, exit: 80, cross: 150, speed_limit: 13.89}
  junction: {type: priority_stop, sign: stop_sign, gap: 3.0, full_stop: 1.0}
  traffic:
    - {from: south, vehs_per_hour: 300}
    - {from: north, vehs_per_hour: 300}
  vehicle: {length: 4.5, accel: 2.6, max_decel: 7.5, comfort_decel: 2.0}
  actions:
    move: {speed: 13.89}
    attention: {speed: 11.0, decel: 1.0}
    slow_down: {speed: 8.0, decel: 1.5}
    prepare_to_stop: {speed: 5.0, decel: 2.0}
    stop: {stop: line, decel: 2.5}
