"""Gymnasium and PettingZoo environments for the fuzzy RL experiments (imports nothing from fuzzyrl)."""
