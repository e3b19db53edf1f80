"""Write tests/power/data/pinned_solver.npz: the outputs of the solver of the day on tests/power/pinned_cases.py.

Run from the repository root: ``python -m tests.power.make_pinned``. Made once with the port solver (dense port
Jacobian, commit 7bb989f) before the nodal solver replaced it; rerun only to pin a deliberate change.
"""

from __future__ import annotations

import numpy as np

from railnet.power import PowerNetwork

from .pinned_cases import FIXTURE, cases, outputs


def main() -> None:
    data: dict[str, np.ndarray] = {}  # per snapshot: outputs() fields concatenated, and their sizes
    for case in cases():
        net = PowerNetwork(case.topology, case.options)
        for s, (ti, x, p, vmax, conv) in enumerate(case.steps):
            st = net.solve(ti, x, p, vmax, converters=conv)
            out = outputs(st)
            data[f"{case.name}/{s}"] = np.concatenate(list(out.values()))
            data[f"{case.name}/{s}/sizes"] = np.array([len(v) for v in out.values()])
    FIXTURE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(FIXTURE, **data)
    print(f"{FIXTURE}: {len(data)} arrays")


if __name__ == "__main__":
    main()
