# yaml-language-server: $schema=../schemas/spec.schema.json
# The refinement tree of Fig. 2 of Kamale, Haesaert, Vasile (ICRA 2023), with
# a shape level between colour and the exact sign so that case study 1's
# per-distance levels apply: presence at 5 cells, colour at 4, shape at 3,
# exact sign at 2 and closer. Two signs may be in view at once.
name: traffic_signs
description: German warning and regulatory signs, resolved as the car approaches.
trees:
  - name: sign
    max_objects: 2
    root: unknown_sign
    levels: [presence, colour, shape, exact]
    children:
      unknown_sign: [warning_sign, regulatory_sign]
      warning_sign: [red_triangle, yellow_diamond]
      red_triangle: [crossroads_minor_road, traffic_signals_ahead]
      yellow_diamond: [priority_road]
      regulatory_sign: [blue_square, blue_rectangle]
      blue_square: [pedestrian_crossing]
      blue_rectangle: [pedestrian_zone]
perception:
  horizon: 5
  resolution: {5: presence, 4: colour, 3: shape, 2: exact}
layout:
  straight: 5
actions:
  names: [move, attention, slow_down, crawl]
  exclusive: exactly_one
  stationary: "false"
rules:
  env_prog:
    - name: infinitely_often_no_sign
      formula: "!unknown_sign"
  sys_init:
    - name: start_moving
      formula: "move"
  sys_safety:
    - name: full_speed_when_clear
      formula: "X(!unknown_sign) -> X(move)"
    - name: attention_on_presence
      formula: "X(unknown_sign@1..5) -> X(!move)"
    - name: slow_for_warnings
      formula: "X(warning_sign@1..4) & X(!regulatory_sign@0..5) -> X(slow_down)"
    - name: careful_in_pedestrian_areas
      formula: "X(regulatory_sign@1..4) -> X(slow_down | crawl)"
    - name: crawl_at_crossings
      formula: "X(pedestrian_crossing@0..1) | X(pedestrian_zone@0..1) -> X(crawl)"
    - name: no_abrupt_crawl
      formula: "X(crawl) -> (slow_down | crawl)"
  sys_prog:
    - name: move_infinitely_often
      formula: "move"
