# yaml-language-server: $schema=../schemas/scenario.schema.json
# Case study II, event 1: a traffic light at an intersection, reduced traction.
# The paper gives no probabilities; these are plausible, with their sources:
# - light colours: a fixed-time urban signal spends roughly 45% of the cycle
#   red, 5% amber and 40% green, and about 10% of urban intersections on such
#   a route are unsignalized (typical signal timing practice; illustrative).
# - reduced traction: the scenario is set in a wet or icy region, so traction
#   is reduced in most trials (70%).
# - resolution: an intersection (road geometry, the signal mast) is detected
#   at the horizon 4 cells ahead in 85% of trials and surely by 3; the signal
#   head is classified (signalized or not) by 3 cells with 75%; the lamp
#   colour is read by 2 cells in 50% of trials, by 1 cell in 85%, and at the
#   stop line always (glare and occlusion by lead vehicles delay it).
name: traffic_light
spec: ../specs/traffic_light.yaml
event: light
trials: 100
seed: 2023
ground_truth:
  light: {red_light: 0.45, yellow_light: 0.05, green_light: 0.40, unsignalized: 0.10}
  traction: {reduced_traction: 0.70, absent: 0.30}
resolution:
  light:
    intersection: {4: 0.85, 3: 1.0}
    light_type: {3: 0.75, 2: 1.0}
    light_color: {2: 0.50, 1: 0.85, 0: 1.0}
  traction:
    0: {4: 1.0}
# SUMO (`incsym drive`): a signalized crossroads, 50 km/h, 25 m cells; the light
# cycles 67 s (the approach green 30 s, yellow 3 s, then red while the crossing
# road has its green), so a car at the limit arrives on red in about half of the
# episodes. reduced_traction lowers the braking limit from 7.5 to 4.5 m/s^2.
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
  conditions:
    - {when: reduced_traction, max_decel: 4.5}
  actions:
    proceed: {speed: 13.89}
    stop_in_4: {stop: line, decel: 1.0}
    stop_in_3: {stop: line, decel: 1.5}
    stop_in_2: {stop: line, decel: 2.5}
    hard_stop: {stop: line, decel: 4.0}
    infeasible: {stop: line, decel: 6.5}
