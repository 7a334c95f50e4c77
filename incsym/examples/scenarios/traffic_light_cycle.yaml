# yaml-language-server: $schema=../schemas/scenario.schema.json
# A traffic light with a fixed-time cycle (specs/traffic_light_cycle.yaml).
# The cycle is 18 steps: red 9, green 8, yellow 1 (about 90 s at 5 s a
# step; the shares match scenarios/traffic_light.yaml: red 45%, green 40%,
# amber 5%).
# Each trial starts at a random point of the cycle: the ground truth says
# what the light shows at the first step, and the phase offset is drawn
# uniformly among the steps that show it. 10% of intersections are
# unsignalized. Resolution as in scenarios/traffic_light.yaml, with the
# signal head's type known by 1 cell (the spec's guarantee).
name: traffic_light_cycle
spec: ../specs/traffic_light_cycle.yaml
event: light
trials: 100
seed: 2023
ground_truth:
  light: {red_light: 0.45, yellow_light: 0.05, green_light: 0.40, unsignalized: 0.10}
resolution:
  light:
    intersection: {4: 0.85, 3: 1.0}
    light_type: {3: 0.75, 1: 1.0}
    light_color: {2: 0.50, 1: 0.85, 0: 1.0}
dynamics:
  light:
    phases:
      - red_light: 9
      - green_light: 8
      - yellow_light: 1
bad_actions: []
expect:
  min_mean_s: {incremental: 3.5}
  min_paired_difference: 2.0
  min_mean_wait: {incremental: 1.0}
  max_mean_wait: {incremental: 5.0}
# SUMO (`incsym drive`): the crossroads of scenarios/traffic_light.yaml; the light's
# colour in SUMO is the dynamic level, step by step: the car that stopped on red
# waits and proceeds when the controller sees green.
drive:
  cell_length: 25
  road: {approach: 200, exit: 80, cross: 150, speed_limit: 13.89}
  junction:
    type: traffic_light
    colours: {red: red_light, yellow: yellow_light, green: green_light}
    program:
      - {approach: green, duration: 30}
      - {approach: yellow, duration: 3}
      - {approach: red, duration: 2}
      - {approach: red, cross: green, duration: 27}
      - {approach: red, cross: yellow, duration: 3}
      - {approach: red, duration: 2}
    gap: 3.0
  traffic:
    - {from: south, vehs_per_hour: 300}
    - {from: north, vehs_per_hour: 300}
  vehicle: {length: 4.5, accel: 2.6, max_decel: 7.5, comfort_decel: 2.0}
  actions:
    proceed: {speed: 13.89}
    slow_down: {speed: 8.0, decel: 1.5}
    stop: {stop: line, decel: 2.5}
