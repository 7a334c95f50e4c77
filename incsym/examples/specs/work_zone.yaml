# yaml-language-server: $schema=../schemas/spec.schema.json
# The work-zone example of Kamale, Haesaert, Vasile (ICRA 2023), Sec. III-C:
#   env init !work_zone       sys init !move_slow
#   env safety True           sys safety X(work_zone) -> X(move_slow)
#   env progress !work_zone   sys progress !move_slow
# The work zone is a one-node tree seen one cell ahead; the car never stands
# still, so work zones keep coming and going (env safety is otherwise free).
name: work_zone
description: Slow down to the posted limit in a work zone; otherwise drive at full speed.
trees:
  - name: zone
    root: work_zone
perception:
  horizon: 1
  resolution: {1: 0}
layout:
  straight: 1
actions:
  names: [move_slow]
  exclusive: none
  stationary: "false"
rules:
  env_prog:
    - name: infinitely_often_no_work_zone
      formula: "!work_zone"
  sys_init:
    - name: start_fast
      formula: "!move_slow"
  sys_safety:
    - name: slow_in_work_zone
      formula: "X(work_zone) -> X(move_slow)"
  sys_prog:
    - name: infinitely_often_fast
      formula: "!move_slow"
