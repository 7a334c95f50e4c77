# yaml-language-server: $schema=../schemas/spec.schema.json
# A world that changes (docs/semantics.md, section 3.1): the
# tutorial's pedestrian crossing (docs/tutorial.md, section 8), where the
# crossing's state changes while the car waits. Someone steps onto a zebra
# crossing and leaves it; a signal crossing switches between walk and drive.
# The car slows down early when someone may cross, stops at the line while
# someone may cross, and goes once the crossing is clear. The fairness
# assumption says the crossing does not stay blocked for ever.
name: pedestrian_crossing
description: Stop at a pedestrian crossing while someone may cross; go once it is clear.
trees:
  - name: crossing
    root: crossing_ahead
    levels: [presence, kind, state]
    children:
      crossing_ahead: [zebra_crossing, signal_crossing]
      zebra_crossing: [person_on_crosswalk, zebra_clear]
      signal_crossing: [walk_signal, drive_signal]
    dynamic:
      level: state
      changes:
        - person_on_crosswalk -> zebra_clear -> person_on_crosswalk
        - walk_signal -> drive_signal -> walk_signal
      eventually: [zebra_clear, drive_signal]
perception:
  horizon: 3
  resolution: {3: presence, 2: kind, 1: state}
  guaranteed: {2: presence, 1: kind, 0: state}
layout:
  straight: 3
actions:
  names: [proceed, slow_gently, slow_firmly, brake_hard, stop]
  exclusive: exactly_one
  stationary: stop
define:
  may_cross: "crossing_ahead & !zebra_clear & !drive_signal"
rules:
  sys_init:
    - name: start_proceeding
      formula: proceed
  sys_safety:
    - name: proceed_when_no_one_may_cross
      formula: "X(!may_cross) -> X(proceed)"
    - name: first_seen_at_3
      formula: "X(may_cross & crossing_ahead@3) & !may_cross -> X(slow_gently)"
    - name: first_seen_at_2
      formula: "X(may_cross & crossing_ahead@2) & !may_cross -> X(slow_firmly)"
    - name: first_seen_at_1
      formula: "X(may_cross & crossing_ahead@1) & !may_cross -> X(brake_hard)"
    - name: keep_the_maneuver
      formula: >-
        may_cross & X(may_cross & crossing_ahead@1..3) -> (X(slow_gently) <-> slow_gently)
        & (X(slow_firmly) <-> slow_firmly) & (X(brake_hard) <-> brake_hard)
    - name: stop_while_someone_may_cross
      formula: "X(may_cross & crossing_ahead@0) -> X(stop)"
  sys_prog:
    - name: proceed_infinitely_often
      formula: proceed
