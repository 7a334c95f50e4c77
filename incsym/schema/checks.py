"""What the loaders check beyond the JSON Schemas, and where the schemas are stricter.

A file the schema accepts may still be refused by the loader; every such
refusal is one of `SEMANTIC_CHECKS` (tests/test_schema.py holds the fixtures
to it by matching the loader's message against `patterns`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Check:
    """One family of loader checks that a JSON Schema cannot state."""

    files: str  # spec, scenario, trace, or all
    rule: str  # what the loader requires (one sentence, for the reference)
    patterns: tuple[str, ...]  # regexes, one of which the loader's message matches


SEMANTIC_CHECKS: tuple[Check, ...] = (
    Check("all", "The file is UTF-8 YAML with plain values: no syntax errors, duplicate keys, "
          "tags, recursive aliases, alias bombs (over 200,000 values) or nesting deeper than "
          "100 levels, and not empty; every plain value means the same to YAML 1.1 and YAML "
          "1.2, and numbers are written in decimal (below: values that editors read "
          "differently). These are checked while reading, before any schema applies.",
          (r"not valid YAML", r"duplicate key", r"unsupported tag", r"is not a valid !!",
           r"alias refers to itself", r"expands to more than", r"nested more than",
           r"not UTF-8", r"the file is empty", r"so incsym does not guess",
           r"is not a decimal number")),
    Check("all", "Numbers are finite (YAML's `.nan` and `.inf` are numbers to a schema) and "
          "whole numbers are written without a decimal point (`2`, not `2.0`, which a schema "
          "takes as an integer).",
          (r"a finite number", r"got nan", r"got inf", r"must be an integer",
           r"expected an integer", r"expected a level name or depth number; got -?[0-9]+\.0$",
           r"expected a whole number of cells 0\.\.1000; got [0-9]+\.0$")),
    Check("all", "Names are ASCII identifiers matched in full (a trailing line break is not "
          "ignored), at most 64 characters. Tree names and actions (the game's variables) are "
          "reserved by no engine: besides the listed words, no capitalisation of true or "
          "false, and no name starting with True, False or _. Symbols and definitions are "
          "not X, exactly, moving, stationary, none, absent, true or false (any "
          "capitalisation); levels, cells, rules, specs and scenarios are not none or absent "
          "(see the semantics, section 6).",
          (r"must be an identifier", r"is reserved: ", r"is a reserved word")),
    Check("spec", "Tree and action names are not names that omega or gr1py give other "
          "variables: `<v>_<digits>` (the bits of an integer variable `v`, a tree slot or "
          "its cell) and `<v>_next` (gr1py's next value of `v`).",
          (r"has the name of a bit of the integer variable", r"has the name of the next "
           r"value")),
    Check("spec", "The game's state bits (one per action; per object slot, those of its "
          "knowledge and its cell) are within the budget of `--max-state-bits` (default "
          "256).",
          (r"state bits, more than the budget",)),
    Check("spec", "A glitch budget `synthesis.resilience` above 0 needs a Mealy game "
          "(`moore: false`), and its counter's bits fit the state-bit budget with the "
          "game's.",
          (r"resilience needs a Mealy game", r"glitches needs [0-9]+ state bits")),
    Check("spec", "Every formula parses in the rule language (operators, parentheses, "
          "`sym@d`, `sym@lo..hi`, `exactly(sym)`, at most 100 levels of nesting).",
          (r"malformed expression",)),
    Check("spec", "Every name in a formula is a tree symbol, an action, `moving`, "
          "`stationary` or a `define` above it; distances and `exactly()` go on tree symbols "
          "only; `actions.stationary` uses actions only.",
          (r"unknown symbol", r"distances and exactly\(\) apply to tree symbols",
           r"is a perception symbol; only actions", r"is defined by actions\.stationary")),
    Check("spec", "`X` appears only in `env_safety` and `sys_safety` (not in action "
          "constraints), never nested; `env_safety` takes `X` of perception only; "
          "`env_init` does not use actions.",
          (r"X \(next\) is not allowed", r"nested X\(X", r"may not use X of the action",
           r"env_init may not use the action")),
    Check("spec", "A distance range `@lo..hi` is ordered, holds a cell within the horizon "
          "and reaches no farther than the horizon.",
          (r"the range .* is empty", r"no cell within the horizon",
           r"the range .* reaches past the horizon")),
    Check("spec", "Names are unique where they share a namespace: rule names across all parts, "
          "tree names, symbols across trees, actions against symbols and tree variables "
          "(`<tree>`, `<tree>_cell`), definitions against all of these.",
          (r"duplicate rule name", r"duplicate tree name", r"symbols must be unique across",
           r"makes variable .* which is already", r"is already a .*; actions, tree symbols",
           r"is already a .*; a definition needs a new name")),
    Check("spec", "Each tree is a tree: no cycles, one parent per symbol, every listed parent "
          "reachable from the root, and one level name per depth.",
          (r"cycle in refinement tree", r"has two parents", r"is not reachable from the root",
           r"level names .* but the tree has")),
    Check("spec", "Perception tables name known levels (the same depth in every tree they "
          "apply to) or depths within the tree, list each distance once, stay within the "
          "horizon, never get coarser as the distance shrinks, and guarantee no more than "
          "they resolve. `perception.resolution` and `perception.guaranteed` are given only "
          "when some tree has no `resolution` of its own (else nothing would use them).",
          (r"is deeper than the tree", r"unknown level", r"every tree has its own resolution",
           r"has different depths in different",
           r"gets coarser as the distance shrinks", r"is listed twice", r"lies beyond the "
           r"horizon", r"guaranteed depth .* exceeds the resolvable depth")),
    Check("spec", "The layout is a graph towards the target: edges join listed cells, no "
          "self-loops or repeated edges, the target is a listed cell without outgoing edges, "
          "every cell reaches it, every horizon cell has a successor in the horizon, and "
          "`straight: N` (or the default, which needs a whole horizon) reaches the horizon.",
          (r"unknown cell", r"self-loop", r"duplicate edge", r"unknown target cell",
           r"leaves the target", r"has no path to the target", r"all its successors lie",
           r"is shorter than the horizon", r"needs an integer horizon")),
    Check("spec", "A dynamic level (`dynamic:`) holds leaves: a level whose nodes are all "
          "leaves, or sibling leaves of the tree; each change joins two of them with one "
          "parent (or leads to `none`, which ends a chain), and changes something; "
          "`eventually` names members (or `none` when a change leads there) that a chain of "
          "changes reaches from every member, leaving some member out.",
          (r"a dynamic level holds leaves only", r"dynamic symbols are leaves",
           r"is not a sibling of", r"is listed twice; list each leaf once",
           r"outside the dynamic level", r"is not a symbol of the dynamic level",
           r"does not come back by a change", r"changes nothing", r"crosses parents",
           r"cannot occur", r"assumes nothing", r'give either "level: NAME"',
           r"a dynamic level needs",
           r"unknown symbol .* in tree", r"a change is")),
    Check("scenario", "`dynamics` names trees with a dynamic level in the spec and their "
          "members; a phase program lasts at least the spec's `dwell` per phase and changes "
          "only as the spec allows (cyclically, no phase twice in a row), and shows every "
          "member the ground truth may start with; each Markov row sums to 1, and changes "
          "with positive probability only as the spec allows, never taking the event's "
          "object away.",
          (r"has no dynamic level in the spec", r"the spec has no tree", r"is not a member of the "
           r"dynamic", r"is shorter than the spec's dwell", r"two phases in a row",
           r"but the spec allows no change", r"the phase program never shows it",
           r"each row of a Markov chain must sum to 1", r"may leave \(to none\)",
           r"a phase lasts a whole number of steps", r"give one of phases")),
    Check("scenario", "`spec` names an existing spec file (relative to the scenario) that "
          "loads, and `event`, the trees of `ground_truth`, `resolution`, `faults` and "
          "`placement`, their leaves and levels, and `bad_actions` exist in that spec; "
          "`ground_truth` lists every tree, with leaves only (not derived symbols).",
          (r"spec file .* not found", r"unknown event tree", r"unknown tree",
           r"unknown ground symbol", r"is a derived symbol", r"unknown level .* of tree",
           r"unknown action", r"ground_truth: missing tree", r"unknown fault",
           r"cannot read file", r"is a folder .*; give the spec file", r"is not a depth")),
    Check("scenario", "`resolution` gives each level of a tree once, by name or by depth, "
          "and each distance once (4 and 4.0 are one distance).",
          (r"is given twice", r"is listed twice")),
    Check("scenario", "Probabilities are consistent: each tree's sum to 1, the event's object "
          "is never absent, P(resolved) never falls as the car gets closer, a level is never "
          "more likely than the level above it, distances lie within the spec's horizon, and "
          "they agree with the spec (0 where it cannot resolve a level, 1 where it "
          "guarantees one).",
          (r"they must sum to 1", r"must have its object in every trial",
           r"must not fall as the car gets closer", r"is more likely resolved than",
           r"distance must be within", r"it must be 0 there", r"it must be 1 there")),
    Check("scenario", "A `drive:` block (for `incsym drive`) fits its spec: every action of "
          "the spec has a command, within the speed limit and the car's braking limit (a "
          "stationary action stops at the line); the cells (`cell_length` times the layout's "
          "distances) fit the approach road and are longer than one step at the speed limit; "
          "the junction's `sign` and each lamp's leaf are leaves of the event tree whose names "
          "fit the junction type or the colour (`stop`, `yield`, `priority`, `red`, `yellow` "
          "or `amber`, `green`); only a traffic light has `colours` and `program`; the program "
          "shows every colour the tree names, `colours` maps every colour it shows, and no "
          "phase lets both roads go; `conditions` name leaves of other trees; and "
          "`comfort_decel` is at most `max_decel`. `incsym drive` also needs the block.",
          (r"has no command", r"no command; give", r"do not fit the approach road",
           r"is shorter than one step", r"does not match (a|the) ", r"never shows",
           r"colours does not say", r"would both be allowed", r"is not a leaf of the event",
           r"when must name a leaf", r"exceeds the car's braking limit",
           r"has no drive: block", r"at most the speed limit", r"at most the car's max_decel",
           r"junction has no light", r"traffic_light junction shows its colours",
           r"missing: which leaf", r"missing: the light's phases",
           r"a condition changes max_decel", r"its command must stop the car")),
    Check("trace", "Each step has the form of the spec it is played on. For a YAML spec it "
          "maps object slots of the spec to `node@cell` (a symbol and a horizon cell of the "
          "spec) or `none`; for a gr1c or slugs file it maps the file's environment variables "
          "to `true`/`false` (Booleans) or an integer in the variable's domain.",
          (r"unknown object slot", r"unknown symbol .* for slot", r"unknown cell .*node@cell",
           r'expected "node@cell" or "none"', r"unknown environment variable",
           r"is Boolean: give true or false", r"takes an integer in")),
)

#: Where the schemas refuse what the loaders let through (the schema states the intent).
STRICTER: tuple[tuple[str, str], ...] = (
    ("`layout: {straight: N, target: c}`", "the loader ignores `target` beside `straight`; "
     "the straight layout's target is always `c0`"),
    ("a trace's `description` that is not a string", "the loader does not look at it"),
)

#: Plain values that YAML 1.1 (PyYAML) and YAML 1.2 (editors) read differently, and numbers
#: not written in decimal: what you write, YAML 1.1's value, YAML 1.2's value, and what to
#: write instead. The loaders refuse every one of them, naming both readings
#: (`incsym.model.yamlsrc.reading_problem`).
READINGS: tuple[tuple[str, object, object, str], ...] = (
    ("010", 8, 10, "`8` or `10`: no leading zeros (YAML 1.1 reads them as octal)"),
    ("0x0A", 10, 10, "`10` (only decimal numbers are read)"),
    ("0o10", "0o10", 8, "`8`"),
    ("0b11", 3, "0b11", "`3`"),
    ("1_000", 1000, "1_000", "`1000`"),
    ("1:30", 90, "1:30", "`90` (YAML 1.1 reads base 60)"),
    ("5e0", "5e0", 5.0, "`5` or `5.0` (a YAML 1.1 float needs a point, and a sign in "
     "its exponent)"),
    ("2.5e2", "2.5e2", 250.0, "`250` or `2.5e+2`"),
    ("yes", True, "yes", "`true`"),
    ("no", False, "no", "`false`"),
    ("on", True, "on", "`true`"),
    ("off", False, "off", "`false`"),
    ("-.5", "-.5", -0.5, "`-0.5`"),
    ("2024-05-01", "a date", "2024-05-01", "`'2024-05-01'` (quoted: the text)"),
)
