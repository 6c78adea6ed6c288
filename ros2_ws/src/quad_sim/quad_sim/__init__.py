"""Quadrotor and aerial-manipulator simulation core: vehicles, batched dynamics, tasks, episodes."""
