# yaml-language-server: $schema=../schemas/spec.schema.json
# A world that changes (docs/semantics.md, section 3.1): a level
# crossing with barriers, and a train. The barriers are a dynamic level that
# moves at most every 3 steps (dwell: 3); a train near the crossing is first
# approaching, then on the crossing, then gone (a change to none). The car
# slows down while the crossing may be closed or a train is near, stops at
# the line while the barriers may be down or a train is at the crossing, and
# goes once the way is open. Fairness: the barriers do not stay down for
# ever, and a train does not stay for ever.
name: railway_crossing
description: Stop at a level crossing while the barriers are down or a train is there; go once it is open.
trees:
  - name: crossing
    root: level_crossing
    levels: [presence, barriers]
    children:
      level_crossing: [barriers_up, barriers_down]
    resolution: {4: presence, 2: barriers}
    guaranteed: {3: presence, 0: barriers}
    dynamic:
      level: barriers
      changes: ["barriers_up -> barriers_down -> barriers_up"]
      eventually: barriers_up
      dwell: 3
  - name: train
    root: train_near
    levels: [presence, position]
    children:
      train_near: [train_approaching, train_on_crossing]
    resolution: {3: presence, 1: position}
    guaranteed: {0: position}
    dynamic:
      level: position
      changes: ["train_approaching -> train_on_crossing -> none"]
      eventually: none
perception:
  horizon: 4
layout:
  straight: 4
actions:
  names: [proceed, slow_down, stop]
  exclusive: exactly_one
  stationary: stop
define:
  may_be_closed: "level_crossing & !barriers_up"
  closed_at_the_line: "may_be_closed & level_crossing@0 | train_near@0"
rules:
  env_prog:
    - name: crossings_and_trains_come_and_go
      formula: "!level_crossing & !train_near"
  sys_init:
    - name: start_proceeding
      formula: proceed
  sys_safety:
    - name: proceed_when_open
      formula: "X(!may_be_closed & !train_near) -> X(proceed)"
    - name: slow_down_ahead
      formula: "X(!closed_at_the_line & (may_be_closed | train_near)) -> X(slow_down)"
    - name: stop_at_the_line
      formula: "X(closed_at_the_line) -> X(stop)"
  sys_prog:
    - name: proceed_infinitely_often
      formula: proceed
