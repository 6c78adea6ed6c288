"""Objective, metrics, batched rollouts, recording, benchmark and bag analysis."""
