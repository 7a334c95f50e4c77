"""Synthesis: omega game and symbolic controller, tulip reference, vacuity checks."""
