# yaml-language-server: $schema=../schemas/spec.schema.json
# A world that changes (docs/semantics.md, section 3.1): the
# traffic light of case study II (specs/traffic_light.yaml) with a real
# cycle. The light's colour is a dynamic level (red -> green -> yellow ->
# red), so it may change while the car waits at the line; the car stands
# still (stop is stationary) and sees the change. It slows down while the
# light may be red, stops at the line on red or yellow and proceeds on green.
# The fairness assumption says the light does not stay red or yellow for ever.
name: traffic_light_cycle
description: Wait at the line while the light is red or yellow; proceed once it turns green.
trees:
  - name: light
    root: intersection
    levels: [intersection, light_type, light_color]
    children:
      intersection: [traffic_light, unsignalized]
      traffic_light: [red_light, yellow_light, green_light]
    dynamic:
      level: light_color
      changes: ["red_light -> green_light -> yellow_light -> red_light"]
      eventually: green_light
perception:
  horizon: 4
  # as in specs/traffic_light.yaml: occlusion may delay each level, and only
  # at the stop line (distance 0) is the colour sure to be known
  resolution: {4: intersection, 3: light_type, 2: light_color}
  guaranteed: {3: intersection, 1: light_type, 0: light_color}
layout:
  straight: 4
actions:
  names: [proceed, slow_down, stop]
  exclusive: exactly_one
  stationary: stop
define:
  # "may have to stop": an intersection whose light may still be red or yellow
  may_stop: "intersection & !green_light & !unsignalized"
rules:
  sys_init:
    - name: start_proceeding
      formula: proceed
  sys_safety:
    - name: proceed_when_no_stop_is_needed
      formula: "X(!may_stop) -> X(proceed)"
    - name: slow_down_while_it_may_be_red
      formula: "X(may_stop & intersection@1..4) -> X(slow_down)"
    - name: stop_on_red_or_yellow
      formula: "X(may_stop & intersection@0) -> X(stop)"
    - name: go_when_green
      formula: "stop & X(green_light@0) -> X(proceed)"
  sys_prog:
    - name: proceed_infinitely_often
      formula: proceed
