# yaml-language-server: $schema=../schemas/scenario.schema.json
# A level crossing whose barriers move and whose trains pass
# (specs/railway_crossing.yaml). Illustrative numbers:
# - the barriers follow a fixed program: up 9 steps, down 6 (each at least
#   the spec's dwell of 3 steps); they are up at the first step in 60% of
#   trials;
# - a train is near the crossing in 30% of trials (approaching 20%, on the
#   crossing 10%); per step an approaching train reaches the crossing with
#   40%, and a train on the crossing has passed with 50% (a Markov chain;
#   none: it has gone). Train and barriers are drawn independently, so the
#   rules cannot rely on the barriers to announce a train.
# - resolution: the crossing is seen at the horizon in 90% of trials and
#   surely by 3 cells; the barriers' state by 2 cells in 70%, by 1 in 90%,
#   at the line always; the train as the spec resolves it.
name: railway_crossing
spec: ../specs/railway_crossing.yaml
event: crossing
trials: 100
seed: 11
ground_truth:
  crossing: {barriers_up: 0.6, barriers_down: 0.4}
  train: {train_approaching: 0.2, train_on_crossing: 0.1, absent: 0.7}
resolution:
  crossing:
    presence: {4: 0.9, 3: 1.0}
    barriers: {2: 0.7, 1: 0.9, 0: 1.0}
dynamics:
  crossing:
    phases:
      - barriers_up: 9
      - barriers_down: 6
  train:
    markov:
      train_approaching: {train_approaching: 0.6, train_on_crossing: 0.4}
      train_on_crossing: {train_on_crossing: 0.5, none: 0.5}
bad_actions: []
expect:
  min_mean_s: {incremental: 3.5}
  min_paired_difference: 2.0
  max_mean_wait: {incremental: 4.0}
