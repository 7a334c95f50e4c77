# yaml-language-server: $schema=../../schemas/spec.schema.json
# Unrealizable on purpose: the stop-sign rules of specs/stop_sign.yaml plus a
# rule that contradicts stopping at the line. An environment that shows a stop
# sign defeats every controller.
name: stop_sign_contradiction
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
    - name: prepare_for_hexagon
      formula: "X(sign_hexagonal@1..5) -> X(prepare_to_stop)"
    - name: stop_at_the_line
      formula: "X(stop_sign@0) & !stop_sign@0 -> X(stop)"
    - name: go_after_stopping
      formula: "stop_sign@0 & stop -> X(move)"
    - name: no_abrupt_stop
      formula: "X(stop) -> (prepare_to_stop | stop)"
    - name: never_brake_at_the_line
      formula: "X(stop_sign@0) -> X(!stop)"
  sys_prog:
    - name: move_infinitely_often
      formula: "move"
