"""The C target: one C99 header/source pair of a controller, libc only.

The pair declares typed enumerations for the cells, each tree's knowledge
and the actions (the YAML names, prefixed; struct fields keep the YAML names,
mangled where C reserves them, `incsym.export.cnames`), a state struct, and
`<p>_step` (state and perception in, status and actions out) with the
perception monitor inside; no dynamic allocation, no global state, only
constant tables (`incsym.export.tables`). Compiled with ``-D<P>_MAIN`` the
source also has a `main`: ``--identity`` prints where the code came from;
otherwise it reads one raw pair per line on stdin and prints the answer (the
driver of `incsym.export.equivalence`).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

from incsym.export.cnames import Namer, c_comment, c_string
from incsym.export.tables import Diagram, ExportError, Tables, Var

STATUSES = ("OK", "VIOLATION", "NO_ANSWER", "BAD_VALUE")
STATUS_TEXT = {
    "OK": "the perception keeps the assumptions: the answer is in state->actions",
    "VIOLATION": "the perception breaks environment assumptions (listed in the verdict); "
                 "the state is unchanged",
    "NO_ANSWER": "the strategy has no answer to an admissible perception (never for a "
                 "verified controller); the state is unchanged",
    "BAD_VALUE": "a value outside its field's bits (a corrupt perception or state); "
                 "the state is unchanged",
}


def prefix_of(tables: Tables) -> str:
    """The identifier prefix: the spec's name, with the variant unless incremental."""
    base = tables.name if tables.variant == "incremental" else \
        f"{tables.name}_{tables.variant}"
    base = re.sub(r"[^A-Za-z0-9_]", "_", base)
    return base if re.match(r"[A-Za-z]", base) else f"c_{base}"


def identity_json(identity: dict[str, object]) -> str:
    """The identity as one JSON line that is safe in C and Python comments and strings."""
    return json.dumps(identity, ensure_ascii=True).replace("/", "\\/").replace("?", "\\u003f")


@dataclass
class _Names:
    """Every identifier of the generated pair."""

    p: str  # prefix
    P: str  # macro prefix
    globals: Namer
    enum_type: dict[str, str]  # enum key -> type name
    enum_const: dict[tuple[str, int], str]  # (enum key, value) -> constant
    perception_field: dict[str, str]  # env var -> field
    action_field: dict[str, str]  # sys var -> field
    action_const: dict[str, str]  # sys var -> enum constant
    fields: Namer
    actions: Namer


def _names(t: Tables) -> _Names:
    p = prefix_of(t)
    P = p.upper()
    g = Namer()
    for own in ("state", "perception", "actions", "verdict", "status", "action", "init",
                "step", "monitor", "assumption", "identity", "spec_sha256",
                "controller_sha256", "action_name"):
        g(f"{p}_{own}", check=False)
    for s in (*STATUSES, "N_ACTIONS", "N_ASSUMPTIONS", "H", "MAIN"):
        g(f"{P}_{s}", check=False)
    enum_type: dict[str, str] = {}
    enum_const: dict[tuple[str, int], str] = {}
    for v in sorted(t.env, key=lambda v: v.enum != "cell"):  # the cells keep their names
        if v.enum and v.enum not in enum_type:
            enum_type[v.enum] = g(f"{p}_{label(v.enum)}", check=False)
            g(f"{enum_type[v.enum]}_name", check=False)
            for i, sym in enumerate(v.values):
                enum_const[(v.enum, v.lo + i)] = g(f"{P}_{label(v.enum).upper()}_{sym}",
                                                   check=False)
    fields = Namer()
    perception_field = {v.name: fields(v.shown) for v in t.env}
    actions = Namer()
    action_field: dict[str, str] = {}
    action_const: dict[str, str] = {}
    for v in t.mem:
        if v.owner == "sys":
            action_field[v.name] = actions(v.shown)
            action_const[v.name] = g(f"{P}_ACTION_{v.shown}", check=False)
    return _Names(p, P, g, enum_type, enum_const, perception_field, action_field,
                  action_const, fields, actions)


def label(key: str) -> str:
    """An enumeration's name in the code: ``cell``, or the tree's name."""
    return key.partition(":")[2] or key


def _ctype(t: Tables, n: _Names, v: Var) -> str:
    if v.enum:
        return n.enum_type[v.enum]
    return "unsigned char" if v.kind == "bool" else "uint32_t"


def _uint(limit: int) -> str:
    return "uint8_t" if limit < 256 else "uint16_t" if limit < 65536 else "uint32_t"


def render(t: Tables) -> tuple[str, str, str]:
    """The header's and the source's text, and the prefix (file names `<prefix>.h/.c`)."""
    if len(t.assumptions) >= 65536:
        raise ExportError(f"{len(t.assumptions)} environment assumptions; the C verdict "
                          "lists at most 65535")
    n = _names(t)
    return _header(t, n), _source(t, n), n.p


def _doc_lines(t: Tables, n: _Names) -> list[str]:
    ident = t.identity
    lines = [
        f"Controller of spec {t.name} ({t.variant}), exported by incsym "
        f"{ident['incsym_version']} from {ident['spec_file'] or t.name}.",
        "Generated code: do not edit. `incsym verify SPEC --code FILE` checks it",
        "against the controller on every reachable (state, perception) pair.",
        "",
        f"incsym-identity: {identity_json(ident)}",
        "",
        "Use (C99, libc only, no allocation, reentrant: all state is in the struct):",
        "",
        f"    {n.p}_state s;",
        f"    {n.p}_perception p;",
        f"    {n.p}_verdict v;",
        f"    {n.p}_init(&s);",
        "    for (;;) {",
        "        ... fill p from the perception stack ...",
        f"        if ({n.p}_step(&s, &p, &v) == {n.P}_OK) ... apply s.actions ...",
        f"        else ... v.status, and {n.p}_assumption(v.broken[i]) for i < v.n_broken ...",
        "    }",
        "",
        f"{n.p}_step answers the first perception after {n.p}_init with the strategy's",
        "initial choice (the perception checked against env_init), every later one",
        "from the state (checked against env_safety). A perception is checked by the",
        "monitor before the controller steps: on a violation the state is left as it",
        "was, so the caller decides what to do (hold the last actions, fall back, stop).",
        f"{n.p}_monitor runs the same check without stepping.",
        "",
        "Status codes:",
        *(f"  {n.P}_{s} ({i}): {STATUS_TEXT[s]}" for i, s in enumerate(STATUSES)),
        "",
        f"A step reads at most {max(t.strategy.depth(t.init_root), t.strategy.depth(t.step_root))}"
        f" table nodes ({len(t.strategy.nodes)} strategy nodes, {len(t.answers)} answers,",
        f"{len(t.monitor.nodes)} monitor nodes for {len(t.assumptions)} environment assumptions).",
    ]
    mangled = [*n.fields.mangled, *n.actions.mangled, *n.globals.mangled]
    if mangled:
        lines += ["", "Names changed for C:"]
        lines += [f"  {want} is {got} ({why})" for want, got, why in mangled]
    return [c_comment(x) for x in lines]


def _comment_block(lines: list[str]) -> list[str]:
    return ["/*", *(f" * {x}".rstrip() for x in lines), " */"]


def _header(t: Tables, n: _Names) -> str:
    p, P = n.p, n.P
    out = [*_comment_block([f"{p}.h", "", *_doc_lines(t, n)]), f"#ifndef {P}_H",
           f"#define {P}_H", "", "#include <stdint.h>", "", "#ifdef __cplusplus",
           'extern "C" {', "#endif", ""]
    done: set[str] = set()
    for v in t.env:
        if not v.enum or v.enum in done:
            continue
        done.add(v.enum)
        what = ("a cell of the layout in the perception's frame (none: no object)"
                if v.enum == "cell" else
                f"knowledge of tree {label(v.enum)}: the most refined node known (none: "
                "nothing)" if v.name in t.slots or label(v.enum) != v.name else
                f"values of {v.shown}")
        out.append(f"/* {c_comment(what)} */")
        out.append("typedef enum {")
        items = [f"    {n.enum_const[(v.enum, v.lo + i)]} = {v.lo + i}"
                 for i in range(len(v.values))]
        out.append(",\n".join(items))
        out += [f"}} {n.enum_type[v.enum]};", ""]
    acts = [v for v in t.mem if v.owner == "sys"]
    out.append("/* the actions (system variables), as indices */")
    out.append("typedef enum {")
    out.append(",\n".join([*(f"    {n.action_const[v.name]} = {i}" for i, v in enumerate(acts)),
                           f"    {P}_N_ACTIONS = {len(acts)}"]))
    out += [f"}} {p}_action;", ""]
    out.append("/* one perception: each object slot's knowledge and cell */")
    out.append("typedef struct {")
    for v in t.env:
        out.append(f"    {_ctype(t, n, v)} {n.perception_field[v.name]};")
    if not t.env:
        out.append("    unsigned char unused;  /* the spec has no environment variables */")
    out += [f"}} {p}_perception;", ""]
    out.append("/* the controller's answer: 1 for each action it takes */")
    out.append("typedef struct {")
    for v in acts:
        out.append(f"    {_ctype(t, n, v)} {n.action_field[v.name]};")
    if not acts:
        out.append("    unsigned char unused;  /* the spec has no system variables */")
    out += [f"}} {p}_actions;", ""]
    out += ["/* the whole state of the controller: set by init, changed by step only */",
            "typedef struct {",
            "    unsigned char started;  /* 0 until the first answer */",
            f"    {p}_perception perception;  /* the last perception answered */",
            f"    {p}_actions actions;  /* the last answer */",
            "    uint32_t goal;  /* the goal counter: which sys_prog goal is pursued */",
            f"}} {p}_state;", ""]
    out.append("typedef enum {")
    out.append(",\n".join(f"    {P}_{s} = {i}" for i, s in enumerate(STATUSES)))
    out += [f"}} {p}_status;", ""]
    na = len(t.assumptions)
    out += [f"#define {P}_N_ASSUMPTIONS {na}", "",
            "/* what the monitor found: the broken assumptions' indices, in spec order */",
            "typedef struct {", f"    {p}_status status;", "    unsigned n_broken;",
            f"    uint16_t broken[{max(1, na)}];", f"}} {p}_verdict;", "",
            "/* the state before the first perception */",
            f"void {p}_init({p}_state *state);",
            f"/* answer `perception` from `state` (updated on {P}_OK); `verdict` may be 0 */",
            f"{p}_status {p}_step({p}_state *state, const {p}_perception *perception, "
            f"{p}_verdict *verdict);",
            "/* check `perception` against the environment assumptions only */",
            f"{p}_status {p}_monitor(const {p}_state *state, const {p}_perception "
            f"*perception, {p}_verdict *verdict);",
            "/* assumption i's origin in the spec (kind, name, detail, file:line), or 0 */",
            f"const char *{p}_assumption(unsigned i);",
            "/* the YAML name of an action, or 0 */",
            f"const char *{p}_action_name({p}_action action);"]
    for key, typ in n.enum_type.items():
        out.append(f"/* the YAML name of a {label(key)} value, or 0 */")
        out.append(f"const char *{typ}_name({typ} value);")
    out += ["/* where the code came from: one JSON object (format, spec, variant, SHA-256s) */",
            f"const char *{p}_identity(void);",
            "/* the SHA-256 of the spec source and of the controller's strategy BDD */",
            f"const char *{p}_spec_sha256(void);", f"const char *{p}_controller_sha256(void);",
            "", "#ifdef __cplusplus", "}", "#endif", "", f"#endif /* {P}_H */", ""]
    return "\n".join(out)


def _table(name: str, ctype: str, items: list[str], per_line: int = 12) -> list[str]:
    items = items or ["0"]  # ISO C has no empty arrays
    rows = [", ".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    return [f"static const {ctype} {name}[{len(items)}] = {{",
            *(f"    {r}," for r in rows), "};"]


def _diagram(p: str, tag: str, d: Diagram, node_t: str) -> tuple[list[str], str]:
    ref_t = _uint(max([d.n_leaves, *d.children]) + 1)
    base_t = _uint(len(d.children) + 1)
    lines = [f"typedef struct {{ uint8_t slot, shift, mask; {base_t} base; }} {node_t};"]
    nodes = [f"{{{s}, {sh}, {m}, {b}}}" for s, sh, m, b in d.nodes]
    lines += _table(f"{p}_{tag}_nodes_", node_t, nodes, 6)
    lines += _table(f"{p}_{tag}_children_", ref_t, [str(c) for c in d.children])
    lines += ["", f"static uint32_t {p}_{tag}_walk_(uint32_t r, const uint32_t *v)", "{",
              f"    while (r >= {d.n_leaves}u) {{",
              f"        const {node_t} *d = &{p}_{tag}_nodes_[r - {d.n_leaves}u];",
              f"        r = {p}_{tag}_children_[d->base + ((v[d->slot] >> d->shift) & d->mask)];",
              "    }", "    return r;", "}"]
    return lines, ref_t


def _source(t: Tables, n: _Names) -> str:
    p, P = n.p, n.P
    ne, nm = t.n_env, t.n_mem
    acts = [v for v in t.mem if v.owner == "sys"]
    out = [*_comment_block([f"{p}.c", "", *_doc_lines(t, n)]), f'#include "{p}.h"', ""]
    out += [f"#define {P}_NV_ {t.n_values}", f"#define {P}_NREAD_ {2 * ne + nm}",
            f"#define {P}_NSTATE_ {ne + nm}", f"#define {P}_NINIT_ "
            f"{sum(a.part == 'env_init' for a in t.assumptions)}", ""]
    limits = [str((1 << v.width) - 1) for v in [*t.env, *t.mem, *t.env, *t.mem]]
    out.append("/* the largest value each entry of the value vector can hold */")
    out += _table(f"{p}_limit_", "uint32_t", limits)
    out += ["", "/* the strategy: initial and step roots; leaf 0 is no answer, leaf k the"
            " answer k - 1 */"]
    lines, _ = _diagram(p, "s", t.strategy, f"{p}_snode_")
    out += lines
    out.append(f"#define {P}_INIT_ROOT_ {t.init_root}u")
    out.append(f"#define {P}_STEP_ROOT_ {t.step_root}u")
    val_t = _uint(max([1, *(x for a in t.answers for x in a)]) + 1)
    out += ["", "/* the answers: each system variable, then the goal counter */"]
    out += _table(f"{p}_answers_", val_t, [str(x) for a in t.answers for x in a], nm)
    out += ["", "/* the monitor: one root per environment assumption; leaf 0 broken, 1 kept */"]
    lines, _ = _diagram(p, "m", t.monitor, f"{p}_mnode_")
    out += lines
    out += _table(f"{p}_assumption_roots_", "uint32_t", [str(r) for r in t.assumption_roots])
    out += _table(f"{p}_assumption_names_", "char *const",
                  [c_string(f"{a.part}: {a.origin}") for a in t.assumptions], 1)
    out += ["", f"static const char {p}_identity_[] = {c_string(identity_json(t.identity))};",
            ""]

    # loading the value vector
    load = [f"static int {p}_load_(const {p}_state *s, const {p}_perception *p, uint32_t *v)",
            "{", "    unsigned i;", "    (void)p;  /* unused when the spec has no perception */",
            "    if (s->started) {"]
    for i, v in enumerate(t.env):
        load.append(f"        v[{i}] = (uint32_t)s->perception.{n.perception_field[v.name]};")
    for j, v in enumerate(t.mem):
        src = "s->goal" if v.owner == "goal" else f"s->actions.{n.action_field[v.name]}"
        load.append(f"        v[{ne + j}] = (uint32_t){src};")
    load += ["    } else {", f"        for (i = 0; i < {P}_NSTATE_; ++i)", "            v[i] = 0;",
             "    }"]
    for i, v in enumerate(t.env):
        load.append(f"    v[{ne + nm + i}] = (uint32_t)p->{n.perception_field[v.name]};")
    load += [f"    for (i = 0; i < {P}_NREAD_; ++i)",
             f"        if (v[i] > {p}_limit_[i])", "            return 0;", "    return 1;", "}"]
    out += [*load, ""]
    out += [f"static {p}_status {p}_check_(int started, const uint32_t *v, {p}_verdict "
            f"*verdict, {p}_status none)", "{",
            f"    unsigned i, n = 0, end = started ? {P}_N_ASSUMPTIONS : {P}_NINIT_;",
            f"    {p}_status status;",
            f"    for (i = started ? {P}_NINIT_ : 0; i < end; ++i) {{",
            f"        if ({p}_m_walk_({p}_assumption_roots_[i], v) == 0) {{",
            "            if (verdict)", "                verdict->broken[n] = (uint16_t)i;",
            "            ++n;", "        }", "    }",
            f"    status = n ? {P}_VIOLATION : none;", "    if (verdict) {",
            "        verdict->status = status;", "        verdict->n_broken = n;", "    }",
            "    return status;", "}", ""]
    out += [f"static {p}_status {p}_bad_({p}_verdict *verdict)", "{", "    if (verdict) {",
            f"        verdict->status = {P}_BAD_VALUE;", "        verdict->n_broken = 0;", "    }",
            f"    return {P}_BAD_VALUE;", "}", ""]
    out += [f"void {p}_init({p}_state *state)", "{", f"    static const {p}_state zero;",
            "    *state = zero;", "}", ""]
    step = [f"{p}_status {p}_step({p}_state *state, const {p}_perception *perception, "
            f"{p}_verdict *verdict)", "{", f"    uint32_t v[{P}_NV_];", "    uint32_t leaf;",
            f"    if (!{p}_load_(state, perception, v))", f"        return {p}_bad_(verdict);",
            f"    leaf = {p}_s_walk_(state->started ? {P}_STEP_ROOT_ : {P}_INIT_ROOT_, v);",
            "    if (leaf == 0)",
            f"        return {p}_check_(state->started, v, verdict, {P}_NO_ANSWER);",
            "    state->perception = *perception;"]
    for j, v in enumerate(t.mem):
        val = f"{p}_answers_[(leaf - 1) * {nm} + {j}]"
        if v.owner == "goal":
            step.append(f"    state->goal = {val};")
        else:
            step.append(f"    state->actions.{n.action_field[v.name]} = "
                        f"({_ctype(t, n, v)}){val};")
    step += ["    state->started = 1;", "    if (verdict) {",
             f"        verdict->status = {P}_OK;", "        verdict->n_broken = 0;", "    }",
             f"    return {P}_OK;", "}", ""]
    out += step
    out += [f"{p}_status {p}_monitor(const {p}_state *state, const {p}_perception *perception, "
            f"{p}_verdict *verdict)", "{", f"    uint32_t v[{P}_NV_];",
            f"    if (!{p}_load_(state, perception, v))", f"        return {p}_bad_(verdict);",
            f"    return {p}_check_(state->started, v, verdict, {P}_OK);", "}", ""]
    if t.assumptions:
        out += [f"const char *{p}_assumption(unsigned i)", "{",
                f"    return i < {P}_N_ASSUMPTIONS ? {p}_assumption_names_[i] : 0;", "}", ""]
    else:  # no table to index (and `i < 0` would be a warning)
        out += [f"const char *{p}_assumption(unsigned i)", "{", "    (void)i;",
                f"    (void){p}_assumption_names_;", "    return 0;", "}", ""]
    out += _names_table(f"{p}_action_name", f"{p}_action", [v.shown for v in acts], 0)
    for v in t.env:
        if v.enum and f"{v.enum}" in n.enum_type and not any(
                x.enum == v.enum for x in t.env[:t.env.index(v)]):
            out += _names_table(f"{n.enum_type[v.enum]}_name", n.enum_type[v.enum],
                                list(v.values), v.lo)
    out += [f"const char *{p}_identity(void)", "{", f"    return {p}_identity_;", "}", "",
            f"const char *{p}_spec_sha256(void)", "{",
            f"    return {c_string(str(t.identity['spec_sha256']))};", "}", "",
            f"const char *{p}_controller_sha256(void)", "{",
            f"    return {c_string(str(t.identity['controller_sha256']))};", "}", ""]
    out += _main(t, n)
    return "\n".join(out)


def _names_table(fn: str, typ: str, names: list[str], lo: int) -> list[str]:
    if not names:
        return [f"const char *{fn}({typ} value)", "{", "    (void)value;", "    return 0;", "}",
                ""]
    table = _table("names", "char *const", [c_string(x) for x in names], 4)
    return [f"const char *{fn}({typ} value)", "{", *(f"    {x}" for x in table),
            f"    uint32_t i = (uint32_t)value - {lo}u;",
            f"    return i < {len(names)}u ? names[i] : 0;", "}", ""]


def _main(t: Tables, n: _Names) -> list[str]:
    """The optional `main` (``-D<P>_MAIN``): identity, and the pair driver."""
    p, P = n.p, n.P
    ne, nm = t.n_env, t.n_mem
    store = []
    for i, v in enumerate(t.env):
        f = n.perception_field[v.name]
        store.append(f"        s.perception.{f} = ({_ctype(t, n, v)})x[{1 + i}];")
        store.append(f"        p.{f} = ({_ctype(t, n, v)})x[{1 + ne + nm + i}];")
    for j, v in enumerate(t.mem):
        dst = "s.goal" if v.owner == "goal" else f"s.actions.{n.action_field[v.name]}"
        store.append(f"        {dst} = ({'uint32_t' if v.owner == 'goal' else _ctype(t, n, v)})"
                     f"x[{1 + ne + j}];")
    answer = []
    for v in t.mem:
        src = "s.goal" if v.owner == "goal" else f"s.actions.{n.action_field[v.name]}"
        answer.append(f'            printf(" %lu", (unsigned long){src});')
    count = 1 + 2 * ne + nm
    return [
        f"#ifdef {P}_MAIN",
        "/* A tiny command line: `--identity` prints where the code came from. Otherwise",
        " * each line of stdin is one pair: started, the state's perception, actions and",
        " * goal counter, then the new perception (raw values); each output line is the",
        " * status, then the answer (actions and goal counter) or the broken assumptions. */",
        "#include <stdio.h>", "#include <string.h>", "",
        f"static int {p}_read_(unsigned long *x, int count)", "{",
        "    int i, c;", "    for (i = 0; i < count; ++i) {", "        unsigned long y = 0;",
        "        do", "            c = getchar();", "        while (c == ' ' || c == '\\t');",
        "        if (c == EOF)", "            return 0;",
        "        if (c < '0' || c > '9')", "            return -1;",
        "        while (c >= '0' && c <= '9') {",
        "            y = y * 10 + (unsigned long)(c - '0');", "            c = getchar();",
        "        }", "        x[i] = y;",
        "        if (c == '\\n' && i + 1 < count)", "            return -1;", "    }",
        "    while (c == ' ' || c == '\\t' || c == '\\r')", "        c = getchar();",
        "    return c == '\\n' || c == EOF ? 1 : -1;", "}", "",
        "int main(int argc, char **argv)", "{", f"    unsigned long x[{count}];",
        "    int got;",
        "    if (argc > 1 && strcmp(argv[1], \"--identity\") == 0) {",
        f"        puts({p}_identity());", "        return 0;", "    }",
        "    if (argc > 1) {",
        f'        fputs("usage: {p} [--identity] < pairs\\n", stderr);', "        return 2;",
        "    }",
        f"    while ((got = {p}_read_(x, {count})) == 1) {{",
        f"        {p}_state s;", f"        {p}_perception p;", f"        {p}_verdict v;",
        f"        {p}_status r;", "        unsigned i;", f"        {p}_init(&s);",
        "        memset(&p, 0, sizeof p);",
        "        s.started = (unsigned char)(x[0] != 0);", *store,
        f"        r = {p}_step(&s, &p, &v);", '        printf("%d", (int)r);',
        f"        if (r == {P}_OK) {{", *answer, "        } else {",
        "            for (i = 0; i < v.n_broken; ++i)",
        '                printf(" %u", (unsigned)v.broken[i]);', "        }",
        "        putchar('\\n');", "    }",
        "    if (got < 0) {", '        fputs("malformed input line\\n", stderr);',
        "        return 2;", "    }", "    return fflush(stdout) == 0 ? 0 : 1;", "}",
        f"#endif /* {P}_MAIN */", ""]
