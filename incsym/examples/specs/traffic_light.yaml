# yaml-language-server: $schema=../schemas/spec.schema.json
# Case study II, event 1 (Kamale, Haesaert, Vasile, ICRA 2023, Sec. V-B):
# the ego approaches a traffic light at an intersection in a reduced-traction
# region. The incremental car perceives {intersection, traffic_light,
# light_color, reduced_traction}; the baseline only the exact light colour and
# reduced_traction. stop_in_k: come to a stop within k cells; hard_stop: a
# stop within one cell; infeasible: the light is reached before any stop could
# begin; proceed: no stop needed. Maneuvers are executed by low-level
# controllers, so the abstract car never stands still (stationary: false).
name: traffic_light
description: Start stopping as soon as a light that may be red is perceived.
trees:
  - name: light
    root: intersection
    levels: [intersection, light_type, light_color]
    children:
      intersection: [traffic_light, unsignalized]
      traffic_light: [red_light, yellow_light, green_light]
  - name: traction
    root: reduced_traction
    resolution: {4: 0}
perception:
  horizon: 4
  # the deepest level perceivable by distance; occlusion may delay any of
  # them, and only at the stop line (distance 0) is the colour sure to be known
  resolution: {4: intersection, 3: light_type, 2: light_color}
  guaranteed: {0: light_color}
layout:
  straight: 4
actions:
  names: [proceed, stop_in_4, stop_in_3, stop_in_2, hard_stop, infeasible]
  exclusive: exactly_one
  stationary: "false"
define:
  # "may have to stop": an intersection whose light may still be red or yellow
  may_stop: "intersection & !green_light & !unsignalized"
rules:
  env_prog:
    - name: infinitely_often_no_intersection
      formula: "!intersection"
  sys_init:
    - name: start_proceeding
      formula: "proceed"
  sys_safety:
    - name: proceed_when_no_stop_is_needed
      formula: "X(!may_stop) -> X(proceed)"
    - name: first_seen_at_4
      formula: "X(may_stop & intersection@4) & !may_stop -> X(stop_in_4)"
    - name: first_seen_at_3
      formula: "X(may_stop & intersection@3) & !may_stop -> X(stop_in_3)"
    - name: first_seen_at_2
      formula: "X(may_stop & intersection@2 & !reduced_traction) & !may_stop -> X(stop_in_2)"
    - name: reduced_traction_needs_more_room
      formula: "X(may_stop & intersection@2 & reduced_traction) & !may_stop -> X(hard_stop)"
    - name: first_seen_at_1
      formula: "X(may_stop & intersection@1) & !may_stop -> X(hard_stop)"
    - name: first_seen_at_0
      formula: "X(may_stop & intersection@0) & !may_stop -> X(infeasible)"
    - name: keep_the_maneuver
      formula: >-
        may_stop & X(may_stop) -> (X(stop_in_4) <-> stop_in_4) & (X(stop_in_3) <-> stop_in_3)
        & (X(stop_in_2) <-> stop_in_2) & (X(hard_stop) <-> hard_stop)
        & (X(infeasible) <-> infeasible)
  sys_prog:
    - name: proceed_infinitely_often
      formula: "proceed"
