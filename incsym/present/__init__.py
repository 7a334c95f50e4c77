"""Presentation: what the commands print and write, apart from the library that computes it.

The domain packages return data (`incsym.assess.Outcome`, `Explanation`,
...); the modules here turn it into terminal text and JSON documents with
``format_version``. Only the command line imports this package.

* `json.py`: the envelope of every JSON document (docs/json.md).
* `synth.py`, `explain.py`: the reports of `incsym synth` and `incsym explain`.
* `tree.py`: the drawings of refinement trees (`incsym tree`).
"""
