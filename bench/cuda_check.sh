#!/bin/bash
# The prepared GPU check of issue 12 (one short run on a CUDA machine, a few minutes):
# kernels on CUDA vs the CPU results, then env-steps/s at N = 4096 and 65,536.
#   source env.sh; bench/cuda_check.sh
set -u
cd "$(dirname "$0")/.."
python -m pytest -q -p no:cacheprovider -k cuda \
    tests/quad_sim/test_dynamics_kernel.py tests/quad_gc/test_geometric_kernel.py
python bench/kernels.py --device cuda --sizes 4096,65536 --seconds 1 --no-startup \
    --out bench/results/kernels_cuda.json
