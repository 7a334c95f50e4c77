"""Presentation: what the commands print and write, apart from the library that computes it.

The domain packages return data (`incsym.assess.Outcome`, `Explanation`,
...); the modules here turn it into terminal text and JSON documents with
``format_version`` (the envelope is `incsym.jsondoc`, docs/json.md). Only
the command line imports this package.

* `progress.py`: progress lines for a stderr that is not a terminal.
* `synth.py`, `explain.py`: the reports of `incsym synth` and `incsym explain`.
* `batch.py`: what `incsym batch` prints and writes (progress lines, the table,
  JUnit XML, JSON).
* `sweep.py`: sweep.csv, sweep.json, the figures and the report of `incsym sweep`.
* `drive.py`: results.json, episodes.csv, the figures and the report of `incsym drive`.
* `tree.py`: the drawings of refinement trees (`incsym tree`).
"""
