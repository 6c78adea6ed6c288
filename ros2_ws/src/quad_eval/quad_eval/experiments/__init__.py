"""The six experiments of SPEC.md, and the project's motor-lag and seed experiments, as one entry
point (`ros2 run quad_eval experiments`).

registry   the experiments: conditions, the models each needs, the comparisons it names
models     a model reference -> its file, hash, and the command that makes it when missing
runner     batched evaluation of every (model, condition) on the shared 'eval' episodes
ball       the batched ball-catching evaluation (quad_sim.ball)
stats      paired tests over shared episodes (Wilcoxon signed-rank, bootstrap CI), verdicts
tables     Markdown / CSV tables
figures    the figures SPEC.md names
report     per-experiment outputs and docs/results/README.md
ros_parity best of the best through the ROS nodes (benchmark), bag vs offline metrics
"""
