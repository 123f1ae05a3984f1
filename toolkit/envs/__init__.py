"""Gymnasium and rsl-rl environments."""
