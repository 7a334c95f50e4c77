# yaml-language-server: $schema=../schemas/spec.schema.json
# Case study II, event 2 (Kamale, Haesaert, Vasile, ICRA 2023, Sec. V-B): a
# partially visible yield sign. The incremental car perceives {sign_present,
# sign_type, sign_shape, exact_sign}; the baseline only exact_sign.
# yield_in_k: be ready to yield within k cells; infeasible: the sign is
# reached before yielding could begin; proceed: no yielding needed.
name: yield_sign
description: Prepare to yield as soon as a sign that may be a yield sign is perceived.
trees:
  - name: sign
    root: sign_present
    levels: [sign_present, sign_type, sign_shape, exact_sign]
    children:
      sign_present: [red_white_sign, yellow_sign, blue_sign]
      red_white_sign: [inverted_triangle, octagon, red_circle]
      inverted_triangle: [yield_sign]
      octagon: [stop_sign]
      red_circle: [no_entry]
      yellow_sign: [diamond]
      diamond: [priority_road]
      blue_sign: [blue_circle]
      blue_circle: [mandatory_direction]
perception:
  horizon: 4
  # occlusion may delay every level; at the sign itself it is known exactly
  resolution: {4: sign_present, 3: sign_type, 2: sign_shape, 1: exact_sign}
  guaranteed: {0: exact_sign}
layout:
  straight: 4
actions:
  names: [proceed, yield_in_4, yield_in_3, yield_in_2, yield_in_1, infeasible]
  exclusive: exactly_one
  stationary: "false"
define:
  # a red-and-white sign (or one not yet classified) may demand yielding
  may_yield: "sign_present & !yellow_sign & !blue_sign"
rules:
  env_prog:
    - name: infinitely_often_no_sign
      formula: "!sign_present"
  sys_init:
    - name: start_proceeding
      formula: "proceed"
  sys_safety:
    - name: proceed_when_no_yield_is_needed
      formula: "X(!may_yield) -> X(proceed)"
    - name: first_seen_at_4
      formula: "X(may_yield & sign_present@4) & !may_yield -> X(yield_in_4)"
    - name: first_seen_at_3
      formula: "X(may_yield & sign_present@3) & !may_yield -> X(yield_in_3)"
    - name: first_seen_at_2
      formula: "X(may_yield & sign_present@2) & !may_yield -> X(yield_in_2)"
    - name: first_seen_at_1
      formula: "X(may_yield & sign_present@1) & !may_yield -> X(yield_in_1)"
    - name: first_seen_at_0
      formula: "X(may_yield & sign_present@0) & !may_yield -> X(infeasible)"
    - name: keep_the_maneuver
      formula: >-
        may_yield & X(may_yield) -> (X(yield_in_4) <-> yield_in_4) & (X(yield_in_3) <-> yield_in_3)
        & (X(yield_in_2) <-> yield_in_2) & (X(yield_in_1) <-> yield_in_1)
        & (X(infeasible) <-> infeasible)
  sys_prog:
    - name: proceed_infinitely_often
      formula: "proceed"
