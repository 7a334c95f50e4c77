# yaml-language-server: $schema=../../schemas/trace.schema.json
# spec: ../railway_crossing.yaml
description: >
  A level crossing comes into view 4 cells ahead, with a train near it, and
  its barriers are down. The car stops at the line while the train
  approaches, crosses and leaves; then the barriers rise and the car goes.
steps:
  - {}
  - {crossing: level_crossing@c4}
  - {crossing: level_crossing@c3, train: train_near@c3}
  - {crossing: barriers_down@c2, train: train_near@c2}
  - {crossing: barriers_down@c1, train: train_approaching@c1}
  - {crossing: barriers_down@c0, train: train_approaching@c0}
  - {crossing: barriers_down@c0, train: train_on_crossing@c0}
  - {crossing: barriers_down@c0, train: train_on_crossing@c0}
  - {crossing: barriers_down@c0}
  - {crossing: barriers_up@c0}
  - {}
