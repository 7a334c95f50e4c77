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
