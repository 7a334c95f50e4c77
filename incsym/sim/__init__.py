"""Paired-trial simulation of the baseline and incremental controllers."""
