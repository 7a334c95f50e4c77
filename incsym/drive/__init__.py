"""`incsym drive`: both controllers of a scenario driven in Eclipse SUMO, paired per episode.

The data path (docs/drive.md has the semantics, docs/architecture.md the layout)::

    scenario YAML with a drive: block
      -> world.py    load_drive          -> DriveWorld (validated: road, junction, traffic,
                                            vehicle, conditions, each action's command)
      -> network.py  build_network       -> Network (netconvert from plain XML in a private
                                            temporary folder; routes; link indices, geometry)
      -> episode.py  draw_episode        -> EpisodeDraw (perception draws, light offset,
                                            SUMO seed: one per episode, shared by both cars)
                     drive_episode       -> Run (one car in one SUMO simulation, the
                                            controller stepped on every new cell)
      -> metrics.py  run_metrics         -> per-run metrics (collisions, violations, time
                                            gaps, s in metres, peak deceleration and jerk)
      -> run.py      run_drive           -> DriveResult (episodes on forked workers, in
                                            episode order), statistics

The files and the report (results.json, episodes.csv, the figures) are
`incsym.present.drive`.

Eclipse SUMO is an optional extra (``pip install "incsym[sumo]"``); `sumo.py`
finds it and says how to install it when it is missing.
"""
