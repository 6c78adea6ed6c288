"""Offline optimisation: PPO training and Optuna GC tuning on the batched simulator."""
