"""Run a slow sweep into a cache (tests/sweep/test_resume.py kills it half-way). Args: CACHE COUNTER N WORKERS."""

import sys

from railnet.sweep import run_cases
from sweep.casefns import work

if __name__ == "__main__":
    cache, counter, n, workers = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    cases = [{"x": float(i), "seed": i, "counter": counter, "sleep_s": 0.2} for i in range(n)]
    run_cases(work, cases, workers=workers, cache_dir=cache, progress=False)
