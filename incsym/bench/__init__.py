"""`incsym bench`: the benchmark family, the measurements and their report.

- `family`: P(H, L, b, K) as ordinary spec YAML (`incsym bench generate`);
- `measure`: timing primitives (in process, new processes, controller steps);
- `worker`: measurements that each run in a fresh process;
- `run`: the plans (full for `make bench`, quick), the run and the targets;
- `report`: RESULTS.md and the log-log plot.
"""
