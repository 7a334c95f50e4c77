# incsym developer tasks. `make help` lists them.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export PIP_CONSTRAINT := $(CURDIR)/constraints.txt
export PIP_BUILD_CONSTRAINT := $(CURDIR)/constraints.txt
export PIP_DISABLE_PIP_VERSION_CHECK := 1
# The venv's own build tools, whatever it starts with (a new venv has pip 23.2
# and setuptools 65.5): constraints.txt keeps setuptools in [70.1, 81).
BOOTSTRAP := "pip>=25.3" "setuptools>=70.1,<81" wheel
# Byte-compile incsym in the checkout, as a wheel install does: a machine that
# sets PYTHONDONTWRITEBYTECODE (this project's does) otherwise compiles every
# module from source in every new process (about 0.1 s of each CLI run).
# Up-to-date files are skipped, so this costs about 0.05 s.
COMPILE = $(BIN)/python -m compileall -q incsym >/dev/null

.DEFAULT_GOAL := help
.PHONY: help install test test-slow test-all lint demo bench wheel clean

help: ## list the tasks
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-9s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade $(BOOTSTRAP)
	$(BIN)/python -m pip install -q -e ".[dev]"
	touch $(STAMP)

install: $(STAMP) ## create .venv and install incsym with dev tools (idempotent)

# The fast suite runs in TEST_JOBS pytest-xdist workers (every test keeps its files in
# its own tmp_path, the session's incsym cache is per worker, ports are the OS's);
# `make test TEST_JOBS=0` runs it in one process. The slow suites run in one process:
# their concurrency and signal tests time their own processes.
TEST_JOBS ?= 2

test: $(STAMP) ## run the fast test suite (under a minute on 2 idle cores; installs first if needed)
	@$(COMPILE)
	$(BIN)/python -m pytest -q -m "not slow" -n $(TEST_JOBS) --durations=10

test-slow: $(STAMP) ## run only the slow suites (CI runs them after `make test`)
	@$(COMPILE)
	$(BIN)/python -m pytest -q -m slow --durations=10

test-all: $(STAMP) ## run every test, the slow property suites included
	@$(COMPILE)
	$(BIN)/python -m pytest -q

lint: $(STAMP) ## ruff and mypy
	$(BIN)/ruff check incsym tests
	$(BIN)/mypy incsym

demo: $(STAMP) ## the main job: incsym compare on the shipped default (case study II)
	@$(COMPILE)
	$(BIN)/incsym compare --out incsym-out

bench: $(STAMP) ## measure the targets (incsym bench): bench/results.json, RESULTS.md, plot
	@$(COMPILE)
	$(BIN)/incsym bench --out bench

wheel: $(STAMP) ## build dist/incsym-<version>-py3-none-any.whl (install it with --build-constraint constraints.txt)
	$(BIN)/python -m pip wheel -q --no-deps -w dist .

clean: ## remove the venv, caches and outputs
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache incsym-out build dist *.egg-info
