"""`incsym sweep`: mean s over a grid of scenario (and spec) parameters.

* `params.py`: `--param KEY=V1,V2,...` checked against the files, and the grid.
* `work.py`: the unit of work (`Chunk`), controllers as bytes (`Blob`), trial seeds.
* `points.py`: a grid point and its statistics (`PointResult`).
* `run.py`: points, synthesis once per distinct spec, the executors (`run_sweep`).
* `drive.py`: a drive sweep, every point's episodes in SUMO (`DrivePoint`, `DriveChunk`).

sweep.csv, sweep.json, the figures and the terminal report are
`incsym.present.sweep`.
"""

from __future__ import annotations

from incsym.sweep.params import Param, ParamError, grid, parse_params
from incsym.sweep.points import PointResult
from incsym.sweep.run import SweepResult, run_sweep

__all__ = ["Param", "ParamError", "PointResult", "SweepResult", "grid", "parse_params",
           "run_sweep"]
