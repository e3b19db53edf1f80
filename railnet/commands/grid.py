"""The value grids of the command line (``--requests``, ``--positions``, ``--speeds``): one parser, one meaning."""

from __future__ import annotations

import math

from railnet.errors import InputError, Problem

GRID_HELP = "FROM:TO:STEP (FROM, FROM+STEP, ... and TO itself, also when the step does not land on it) or a comma list"


def parse_grid(spec: str, option: str, lo: float | None = None, hi: float | None = None,
               unit: str = "") -> list[float]:
    """Values of ``FROM:TO:STEP`` or of a comma list, as floats.

    ``FROM:TO:STEP`` gives FROM, FROM + STEP, ... up to TO, and TO itself when the last step falls short of it
    (``0:100:30`` is 0, 30, 60, 90, 100), so the end of a range is always computed. Every value must be finite and
    within [lo, hi] (None: unbounded); an empty list, TO < FROM or STEP <= 0 is an InputError naming ``option``.
    """
    what = f" [{unit}]" if unit else ""
    problem = f"expected FROM:TO:STEP{what} (TO >= FROM, STEP > 0) or a comma list of numbers, got {spec!r}"
    try:
        if ":" in spec:
            parts = [float(x) for x in spec.split(":")]
            if len(parts) != 3 or not all(math.isfinite(x) for x in parts):
                raise ValueError
            a, b, st = parts
            if not (st > 0 and b >= a):
                raise ValueError
            n = int(math.floor((b - a) / st + 1e-9))
            vals = [round(a + k * st, 10) for k in range(n + 1)]
            if b - vals[-1] > 1e-9 * max(1.0, abs(b)):
                vals.append(b)
        else:
            vals = [float(x) for x in spec.split(",") if x.strip()]
    except ValueError:
        raise InputError(Problem(option, "", problem)) from None
    if not vals:
        raise InputError(Problem(option, "", f"empty range: {problem}"))
    for v in vals:
        if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
            rng = f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
            raise InputError(Problem(option, "", f"every value must be a finite number in {rng}{what}, got {v:g}"))
    return vals
