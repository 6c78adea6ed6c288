"""Independent eager-torch transcriptions of the per-vehicle formulas (dynamics, GC law,
objective, observation). Test oracles only: production runs the Warp kernels."""
