# yaml-language-server: $schema=../schemas/scenario.schema.json
# The yield sign of case study II with independent draws per level: each
# level has its own recognition, which fires at its own distance, and the car
# knows the deepest level that has fired (the coarser ones follow from it).
# A sign that is partly hidden may show its red-and-white colour before the
# detector is sure an object is there, so the colour class is often already
# known at first detection (with nested draws it never is). The numbers are
# the shipped yield_sign scenario's except for the colour class, whose own
# recognition is likelier than the presence detector at 3 cells; they are
# illustrative.
name: yield_sign_independent
description: The yield sign with independent draws per level; its colour class is often known at first detection.
spec: ../specs/yield_sign.yaml
event: sign
trials: 100
seed: 2023
coupling: independent
ground_truth:
  sign:
    yield_sign: 0.60
    stop_sign: 0.10
    no_entry: 0.05
    priority_road: 0.15
    mandatory_direction: 0.10
resolution:
  sign:
    sign_present: {4: 0.60, 3: 0.70, 2: 1.0}
    sign_type: {3: 0.80, 2: 0.90, 1: 1.0}
    sign_shape: {2: 0.50, 1: 0.80, 0: 1.0}
    exact_sign: {1: 0.70, 0: 1.0}
bad_actions: [yield_in_1, infeasible]
expect:
  min_mean_s: {incremental: 3.0}
  min_paired_difference: 2.0
