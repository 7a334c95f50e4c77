# yaml-language-server: $schema=../../schemas/trace.schema.json
# spec: ../pedestrian_crossing.yaml
description: >
  A zebra crossing comes into view 3 cells ahead and is resolved level by
  level; someone is on the crosswalk when the car reaches the line, stays
  there for three steps while the car waits, and then the crosswalk is clear.
steps:
  - {}
  - {crossing: crossing_ahead@c3}
  - {crossing: zebra_crossing@c2}
  - {crossing: person_on_crosswalk@c1}
  - {crossing: person_on_crosswalk@c0}
  - {crossing: person_on_crosswalk@c0}
  - {crossing: person_on_crosswalk@c0}
  - {crossing: zebra_clear@c0}
  - {}
