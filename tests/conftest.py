"""Run every test from the repo root, so relative spec paths resolve."""

from __future__ import annotations

import pytest

from helpers import ROOT


@pytest.fixture(autouse=True)
def _chdir_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
