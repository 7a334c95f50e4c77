"""Step times of exported code, for `incsym bench` (beside `Controller.step`).

`code_step_times` exports a controller to C and to Python in a private
folder and times one step of each on the same (state, perception) pairs:

- C: the pair is compiled with ``cc -std=c99 -O2`` together with a timing
  driver (`bench_source`, written here, not part of the exported code) that
  loads every pair into arrays of structs, then, for several rounds of the
  pairs in a shuffled order, times blocks of `BLOCK` consecutive steps with
  ``clock_gettime(CLOCK_MONOTONIC)``: the per-step time of a block is its
  time over `BLOCK` (a single step is shorter than the clock's resolution).
  Each step starts from a copy of the pair's state, as the exported
  ``step`` updates it;
- Python: the module imported from its file; each call is timed alone with
  ``perf_counter_ns`` (as `Controller.step` is), the state reset untimed.
"""

from __future__ import annotations

import random
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

from incsym.export import c as c_target
from incsym.export import python as py_target
from incsym.export.c import _ctype, _names
from incsym.export.equivalence import CompileError, PythonCode, Reference, compiler
from incsym.export.tables import Tables, build_tables

BLOCK = 32
ROUNDS = 20


def bench_source(t: Tables, count: int, block: int = BLOCK, rounds: int = ROUNDS) -> str:
    """A C timing driver for the exported pair of `t` (`count` pairs on stdin)."""
    n = _names(t)
    p = n.p
    ne, nm = t.n_env, t.n_mem
    store = []
    for i, v in enumerate(t.env):
        f = n.perception_field[v.name]
        store.append(f"        S[k].perception.{f} = ({_ctype(t, n, v)})x[{1 + i}];")
        store.append(f"        P[k].{f} = ({_ctype(t, n, v)})x[{1 + ne + nm + i}];")
    for j, v in enumerate(t.mem):
        dst = "S[k].goal" if v.owner == "goal" else f"S[k].actions.{n.action_field[v.name]}"
        typ = "uint32_t" if v.owner == "goal" else _ctype(t, n, v)
        store.append(f"        {dst} = ({typ})x[{1 + ne + j}];")
    width = 1 + 2 * ne + nm
    return "\n".join([
        "/* incsym bench: time the exported step (not part of the exported code) */",
        "#define _POSIX_C_SOURCE 199309L",
        "#include <stdio.h>", "#include <stdlib.h>", "#include <time.h>",
        f'#include "{p}.h"', "",
        f"#define N_ {max(1, count)}", f"#define W_ {width}", f"#define BLOCK_ {block}",
        f"#define ROUNDS_ {rounds}", "",
        f"static {p}_state S[N_];", f"static {p}_perception P[N_];",
        "static unsigned order[N_];",
        "static double per_step[ROUNDS_ * (N_ / BLOCK_ + 1)];", "",
        "static int cmp(const void *a, const void *b)", "{",
        "    double x = *(const double *)a, y = *(const double *)b;",
        "    return (x > y) - (x < y);", "}", "",
        "static double now(void)", "{", "    struct timespec ts;",
        "    clock_gettime(CLOCK_MONOTONIC, &ts);",
        "    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;", "}", "",
        "int main(void)", "{",
        "    unsigned long x[W_];", "    unsigned k, r, i, nb = 0, sink = 0;",
        "    unsigned long seed = 12345;",
        "    for (k = 0; k < N_; ++k) {", "        int c;",
        f"        {p}_init(&S[k]);",
        "        for (i = 0; i < W_; ++i)",
        "            if (scanf(\"%lu\", &x[i]) != 1)", "                return 2;",
        "        S[k].started = (unsigned char)(x[0] != 0);", *store,
        "        order[k] = k;", "        (void)c;", "    }",
        "    for (r = 0; r < ROUNDS_; ++r) {",
        "        for (k = N_ - 1; k > 0; --k) {  /* shuffle (a fixed LCG) */",
        "            unsigned j, tmp;",
        "            seed = seed * 6364136223846793005UL + 1442695040888963407UL;",
        "            j = (unsigned)((seed >> 33) % (k + 1));",
        "            tmp = order[k]; order[k] = order[j]; order[j] = tmp;", "        }",
        "        for (k = 0; k + BLOCK_ <= N_; k += BLOCK_) {",
        "            double t0 = now();",
        "            for (i = 0; i < BLOCK_; ++i) {",
        f"                {p}_state s = S[order[k + i]];",
        f"                sink += (unsigned){p}_step(&s, &P[order[k + i]], 0);",
        "                sink += s.goal;", "            }",
        "            per_step[nb++] = (now() - t0) / BLOCK_;", "        }", "    }",
        "    if (nb == 0)", "        return 3;",
        "    qsort(per_step, nb, sizeof per_step[0], cmp);",
        "    printf(\"%.3f %.3f %u %u\\n\", per_step[nb / 2], per_step[(nb * 99) / 100], nb,",
        "           sink & 1u);",
        "    return 0;", "}", ""])


def code_step_times(ctrl: Any, pairs: list[tuple[dict[str, Any], dict[str, Any]]],
                    rounds: int = 5) -> dict[str, Any]:
    """Median and 99th percentile of the exported C step (ns) and Python step (us)
    on `pairs` (states and next perceptions of `Controller.step`)."""
    ref = Reference(ctrl)
    raw = [(ref.vec(s), tuple(int(e[v]) for v in ref.env)) for s, e in pairs]
    tmp = Path(tempfile.mkdtemp(prefix="incsym-bench-code-"))
    try:
        out: dict[str, Any] = {}
        tables = build_tables(ctrl, "python")  # once for both targets (the identity aside)
        text, name = py_target.render(tables)
        (tmp / f"{name}.py").write_text(text)
        out.update(_python_times(PythonCode(tmp / f"{name}.py"), raw, rounds))
        if shutil.which(compiler()[0]) is not None and raw:
            tables.identity = {**tables.identity, "target": "c"}
            out.update(_c_times(tables, raw, tmp))
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _python_times(code: PythonCode, raw: list[tuple[tuple[int, ...], tuple[int, ...]]],
                  rounds: int) -> dict[str, Any]:
    m = code.mod
    rng = random.Random(1)
    step = m.step
    clock = time.perf_counter_ns
    states = []
    for vec, perc in raw:
        s = m.new_state()
        s.started = True
        s.values = list(vec)
        states.append((s, list(vec), list(perc)))
    times: list[int] = []
    for _ in range(rounds):
        rng.shuffle(states)
        for s, start, e in states:
            s.values[:] = start
            t0 = clock()
            step(s, e)
            times.append(clock() - t0)
    times.sort()
    return {"python_median_us": statistics.median(times) / 1000,
            "python_p99_us": times[min(len(times) - 1, int(0.99 * len(times)))] / 1000}


def _c_times(tables: Tables, raw: list[tuple[tuple[int, ...], tuple[int, ...]]],
             tmp: Path) -> dict[str, Any]:
    header, text, prefix = c_target.render(tables)
    (tmp / f"{prefix}.h").write_text(header)
    source = tmp / f"{prefix}.c"
    source.write_text(text)
    block = min(BLOCK, len(raw))
    rounds = max(ROUNDS, -(-4000 * block // len(raw)))  # at least about 4000 blocks' worth
    (tmp / "bench.c").write_text(bench_source(tables, len(raw), block, rounds))
    exe = tmp / "bench"
    cmd = [*compiler(), "-std=c99", "-O2", f"-I{tmp}", str(tmp / "bench.c"), str(source),
           "-o", str(exe)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode:
        raise CompileError(f"the bench driver does not compile: {done.stderr.strip()[:500]}")
    lines = "\n".join(" ".join(map(str, (1, *vec, *perc))) for vec, perc in raw) + "\n"
    run = subprocess.run([str(exe)], input=lines, capture_output=True, text=True, check=False)
    if run.returncode:
        raise CompileError(f"the bench driver failed (exit {run.returncode})")
    median, p99, blocks, _ = run.stdout.split()
    return {"c_median_ns": float(median), "c_p99_ns": float(p99), "c_blocks": int(blocks),
            "c_block": block}
