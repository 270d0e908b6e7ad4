"""``python -m benchmarks --out DIR [--ticks N] [--quick]``: the benchmark suite (:mod:`benchmarks.suite`)."""

import os
import sys

# One BLAS/OpenMP thread, set before numpy loads (benchmarks.suite also limits them at run time when
# threadpoolctl is installed): a 1 kHz control loop does not share its core with BLAS threads.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from .suite import main

sys.exit(main())
