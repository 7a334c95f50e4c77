"""Run every test from the repo root, so relative spec paths resolve; keep incsym's
disk cache (controllers) in a temporary folder, never the user's;
give the slow tests a longer time limit than the fast ones (pyproject.toml)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from helpers import ROOT

SLOW_TIMEOUT = 1800
"""Seconds a test marked slow may run (the fast ones: `timeout` in pyproject.toml)."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.get_closest_marker("slow") and not item.get_closest_marker("timeout"):
            item.add_marker(pytest.mark.timeout(SLOW_TIMEOUT))


@pytest.fixture(autouse=True)
def _chdir_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """INCSYM_CACHE_DIR for the session (subprocesses inherit it)."""
    path = tmp_path_factory.mktemp("incsym-cache")
    old = os.environ.get("INCSYM_CACHE_DIR")
    os.environ["INCSYM_CACHE_DIR"] = str(path)
    yield path
    if old is None:
        del os.environ["INCSYM_CACHE_DIR"]
    else:
        os.environ["INCSYM_CACHE_DIR"] = old
