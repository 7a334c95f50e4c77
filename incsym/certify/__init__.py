"""Certificates of unrealizability: environment counter-strategies, saved and played.

`counter.py` computes a symbolic counter-strategy from the game's losing
region, `store.py` saves and loads it, `play.py` plays it against a
controller. Its independent checker is `incsym.verify.counter`.
"""
