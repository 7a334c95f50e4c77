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
