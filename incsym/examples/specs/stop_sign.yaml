# yaml-language-server: $schema=../schemas/spec.schema.json
# Case study 1 of Kamale, Haesaert, Vasile (ICRA 2023), Sec. V-A.
# A straight road of unit cells; one sign at a time; the car perceives its
# presence 5 cells ahead, its colour at 4, its shape at 3 and the exact sign
# from 2 cells on. Cell c0 is the sign's own cell (the stop line).
name: stop_sign
description: >
  Approach a stop sign with incremental perception: attention on presence,
  slow down for red, prepare to stop for the hexagon, stop at the line, go.
trees:
  - name: sign
    root: sign_present
    levels: [presence, colour, shape, exact]
    children:
      sign_present: [sign_red]
      sign_red: [sign_hexagonal]
      sign_hexagonal: [stop_sign]
perception:
  horizon: 5
  resolution: {5: presence, 4: colour, 3: shape, 2: exact}
layout:
  straight: 5
actions:
  names: [move, attention, slow_down, prepare_to_stop, stop]
  exclusive: exactly_one
  stationary: stop
rules:
  env_prog:
    - name: no_stop_sign_infinitely_often
      formula: "!stop_sign"
  sys_init:
    - name: start_moving
      formula: "move"
  sys_safety:
    - name: full_speed_when_clear
      formula: "X(!sign_present) -> X(move)"
    # cautious driving by knowledge level (only while the sign is still ahead)
    - name: attention_on_presence
      formula: "X(exactly(sign_present)@1..5) -> X(attention)"
    - name: slow_down_for_red
      formula: "X(exactly(sign_red)@1..5) -> X(slow_down)"
    - name: prepare_for_hexagon
      formula: "X(sign_hexagonal@1..5) -> X(prepare_to_stop)"
    # the stop itself: arriving at the line forces a stop, and a stop there is
    # followed by moving on (which passes the sign)
    - name: stop_at_the_line
      formula: "X(stop_sign@0) & !stop_sign@0 -> X(stop)"
    - name: go_after_stopping
      formula: "stop_sign@0 & stop -> X(move)"
    # braking limits: a stop needs prepare_to_stop (or a stop) just before it
    - name: no_abrupt_stop
      formula: "X(stop) -> (prepare_to_stop | stop)"
  sys_prog:
    - name: move_infinitely_often
      formula: "move"
