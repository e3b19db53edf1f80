"""Distributed, resumable case runs: every case is a pure function of its inputs, cached on disk by content hash.

``run_cases(fn, cases)`` runs ``fn(case)`` for each case on a local process pool (default), in-process
(``workers=1``), or on a Dask cluster (``scheduler=`` / ``dask_local=True``); with ``cache_dir`` each finished
result is stored under a key hashing the function, its version, the case's parameters and the bytes of the input
files it names, so an interrupted run resumes where it stopped and a changed input is recomputed.
"""

from railnet.sweep.cache import ResultCache
from railnet.sweep.errors import CaseFailed, SweepError
from railnet.sweep.keys import Case, case_function, case_key, scenario_files
from railnet.sweep.runner import run_cases

__all__ = ["Case", "CaseFailed", "ResultCache", "SweepError", "case_function", "case_key", "run_cases",
           "scenario_files"]
