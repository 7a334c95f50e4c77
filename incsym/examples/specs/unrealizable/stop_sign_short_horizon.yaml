# yaml-language-server: $schema=../../schemas/spec.schema.json
# Unrealizable on purpose: the stop-sign rules of specs/stop_sign.yaml with a
# horizon of one cell. The car first sees the sign one cell before the line,
# knowing only that a sign is present; attention is then required, yet a stop
# needs prepare_to_stop just before it. No controller can comply.
name: stop_sign_short_horizon
trees:
  - name: sign
    root: sign_present
    levels: [presence, colour, shape, exact]
    children:
      sign_present: [sign_red]
      sign_red: [sign_hexagonal]
      sign_hexagonal: [stop_sign]
perception:
  horizon: 1
  resolution: {1: presence, 0: exact}
layout:
  straight: 1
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
    - name: attention_on_presence
      formula: "X(exactly(sign_present)@1) -> X(attention)"
    - name: stop_at_the_line
      formula: "X(stop_sign@0) & !stop_sign@0 -> X(stop)"
    - name: go_after_stopping
      formula: "stop_sign@0 & stop -> X(move)"
    - name: no_abrupt_stop
      formula: "X(stop) -> (prepare_to_stop | stop)"
  sys_prog:
    - name: move_infinitely_often
      formula: "move"
