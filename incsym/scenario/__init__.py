"""Scenarios: the stochastic perception used only for simulation."""

from incsym.scenario.loader import Scenario, load_scenario

__all__ = ["Scenario", "load_scenario"]
