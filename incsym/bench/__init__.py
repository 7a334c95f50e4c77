"""`incsym bench`: the benchmark family, the measurements and their report.

- `family`: P(H, L, b, K) as ordinary spec YAML (`incsym bench generate`);
- `measure`: timing primitives (in process, new processes, controller steps);
- `worker`: measurements that each run in a fresh process;
- `run`: the plans (full for `make bench`, quick), the run and the targets;
- `targets`: the targets and whether each is met.

results.json, RESULTS.md and the log-log plot are written by
`incsym.present.bench`.
"""
