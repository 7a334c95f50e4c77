# yaml-language-server: $schema=../schemas/scenario.schema.json
# Case study II, event 2: a partially visible yield sign.
# The paper gives no probabilities; these are plausible, with their sources:
# - which sign: on the approach modelled here the sign ahead is a yield sign
#   in 60% of trials; the rest are other common signs (stop 10%, no entry 5%,
#   priority road 15%, mandatory direction 10%), illustrative of German
#   roadside sign frequencies.
# - resolution: the sign is partly hidden (foliage, a parked truck), so even
#   its presence is detected at the horizon in only 60% of trials; its colour
#   class by 3 cells in 55%, its shape by 2 cells in 50% and the exact sign by
#   1 cell in 70% of trials; at the sign it is always recognised. Detection
#   rates of partially occluded signs drop steeply with occlusion in published
#   detector evaluations; the numbers here are illustrative.
name: yield_sign
spec: ../specs/yield_sign.yaml
event: sign
trials: 100
seed: 2023
ground_truth:
  sign:
    yield_sign: 0.60
    stop_sign: 0.10
    no_entry: 0.05
    priority_road: 0.15
    mandatory_direction: 0.10
resolution:
  sign:
    sign_present: {4: 0.60, 3: 0.85, 2: 1.0}
    sign_type: {3: 0.55, 2: 0.85, 1: 1.0}
    sign_shape: {2: 0.50, 1: 0.80, 0: 1.0}
    exact_sign: {1: 0.70, 0: 1.0}
bad_actions: [yield_in_1, infeasible]
# SUMO (`incsym drive`): the sign stands at a yield junction (the approach is the
# minor road) with traffic on the crossing road from both sides; 50 km/h, 25 m
# cells. Yielding means slowing to 7 m/s and stopping at the line only if a
# crossing car would come within 3 s of the car's passage; the later the sign is
# recognised, the harder the car has to brake. The junction decides the ground
# truth: the sign is a yield sign in every episode (the other leaves of the tree
# are compare's draws).
drive:
  cell_length: 25
  road: {approach: 200, exit: 80, cross: 150, speed_limit: 13.89}
  junction: {type: yield, sign: yield_sign, gap: 3.0}
  traffic:
    - {from: south, vehs_per_hour: 300}
    - {from: north, vehs_per_hour: 300}
  vehicle: {length: 4.5, accel: 2.6, max_decel: 7.5, comfort_decel: 2.0}
  actions:
    proceed: {speed: 13.89}
    yield_in_4: {speed: 7.0, decel: 1.0, stop: if_conflict}
    yield_in_3: {speed: 7.0, decel: 1.5, stop: if_conflict}
    yield_in_2: {speed: 7.0, decel: 2.5, stop: if_conflict}
    yield_in_1: {speed: 7.0, decel: 4.0, stop: if_conflict}
    infeasible: {speed: 7.0, decel: 6.5, stop: if_conflict}
