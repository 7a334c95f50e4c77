# yaml-language-server: $schema=../schemas/scenario.schema.json
# A pedestrian crossing whose state changes while the car waits, as a
# Markov chain (specs/pedestrian_crossing.yaml). Illustrative numbers
# (docs/tutorial.md builds this crossing step by step):
# - what the crossing is when it comes into view: a zebra crossing with
#   someone on it (30%) or clear (30%), a signal crossing showing walk (20%)
#   or drive (20%);
# - resolution: presence seen at the horizon in 80% of trials and surely by
#   2 cells, the kind by 2 cells in 60%, the state by 1 cell in 70% and at
#   the crossing always (the spec's guarantees);
# - dynamics, per step: a person on the crosswalk has left it with 30%, and
#   someone steps onto a clear one with 10%; a walk signal turns to drive
#   with 20%, drive to walk with 15% (a Markov chain; each row sums to 1).
name: pedestrian_crossing
spec: ../specs/pedestrian_crossing.yaml
event: crossing
trials: 100
seed: 7
ground_truth:
  crossing: {person_on_crosswalk: 0.3, zebra_clear: 0.3, walk_signal: 0.2, drive_signal: 0.2}
resolution:
  crossing:
    presence: {3: 0.8, 2: 1.0}
    kind: {2: 0.6, 1: 1.0}
    state: {1: 0.7, 0: 1.0}
dynamics:
  crossing:
    markov:
      person_on_crosswalk: {person_on_crosswalk: 0.7, zebra_clear: 0.3}
      zebra_clear: {zebra_clear: 0.9, person_on_crosswalk: 0.1}
      walk_signal: {walk_signal: 0.8, drive_signal: 0.2}
      drive_signal: {drive_signal: 0.85, walk_signal: 0.15}
bad_actions: [brake_hard]
expect:
  min_mean_s: {incremental: 2.5}
  min_paired_difference: 1.5
  max_count: {incremental: {brake_hard: 0}}
  max_mean_wait: {incremental: 3.0, baseline: 3.0}
