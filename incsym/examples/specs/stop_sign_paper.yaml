# yaml-language-server: $schema=../schemas/spec.schema.json
# Case study 1 of Kamale, Haesaert, Vasile (ICRA 2023), Sec. V-A, on the
# paper's own road: five unit cells c5 -> c4 -> c3 -> c2 -> c1 and the stop
# sign in the last one (c1, the target; the paper's o_1). The car perceives the
# sign's presence in c5, its colour in c4, its shape in c3 and the exact sign
# in c2 and c1 (the paper's o_5 .. o_1). specs/stop_sign.yaml is the same
# maneuver with a sixth cell: there the sign stands in c0 and is read exactly
# in three cells (c2, c1, c0), here in two.
name: stop_sign_paper
description: >
  The stop sign of case study 1 on the paper's five cells, the sign in the
  last one: presence, colour, shape, then the exact sign one cell before the
  line; stop at the line, go.
trees:
  - name: sign
    root: sign_present
    levels: [presence, colour, shape, exact]
    children:
      sign_present: [sign_red]
      sign_red: [sign_hexagonal]
      sign_hexagonal: [stop_sign]
perception:
  horizon: 4                        # c5 is 4 cells from the sign's cell c1
  resolution: {4: presence, 3: colour, 2: shape, 1: exact}
layout:
  cells: [c5, c4, c3, c2, c1]
  edges: [[c5, c4], [c4, c3], [c3, c2], [c2, c1]]
  target: c1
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
      formula: "X(exactly(sign_present)@1..4) -> X(attention)"
    - name: slow_down_for_red
      formula: "X(exactly(sign_red)@1..4) -> X(slow_down)"
    - name: prepare_for_hexagon
      formula: "X(sign_hexagonal@1..4) -> X(prepare_to_stop)"
    # the stop itself: arriving at the line (c1) forces a stop, and a stop
    # there is followed by moving on (which passes the sign)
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
