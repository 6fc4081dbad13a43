"""Learned and estimated models: handle boxes from depth, grasp distributions, detectors (no PyBullet)."""
