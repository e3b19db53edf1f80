"""railnet: co-simulation of electrified railways (vehicle dynamics, DC traction power, ETCS)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from railnet import _numba_cache

_numba_cache.configure(Path(__file__).parent)  # before any kernel is compiled or loaded

from railnet.errors import InputError  # noqa: E402
from railnet.model.loader import Scenario, load_scenario, load_topology, load_vehicle  # noqa: E402

if TYPE_CHECKING:
    from railnet.results import Results

__all__ = ["InputError", "Scenario", "load_scenario", "load_topology", "load_vehicle", "simulate"]
__version__ = "0.1.0"


def simulate(scenario: Scenario, **overrides: Any) -> Results:
    """Run ``scenario``; overrides: ``dt_s``, ``until_s``, ``record``. See :mod:`railnet.engine.simulate`."""
    from railnet.engine.simulate import simulate as _simulate

    return _simulate(scenario, **overrides)
