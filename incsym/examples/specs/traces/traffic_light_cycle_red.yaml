# yaml-language-server: $schema=../../schemas/trace.schema.json
# spec: ../traffic_light_cycle.yaml
description: >
  An intersection comes into view 4 cells ahead; its light is red from 2
  cells on and stays red for four steps after the car stops at the line,
  then turns green.
steps:
  - {}
  - {light: intersection@c4}
  - {light: traffic_light@c3}
  - {light: red_light@c2}
  - {light: red_light@c1}
  - {light: red_light@c0}
  - {light: red_light@c0}
  - {light: red_light@c0}
  - {light: red_light@c0}
  - {light: green_light@c0}
  - {}
