"""Behaviours: the leaf nodes where trees meet the simulated world."""
