"""railnet: co-simulation of electrified railways (vehicle dynamics, DC traction power, ETCS)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from railnet import _numba_cache

_numba_cache.configure(Path(__file__).parent)  # before any kernel is compiled or loaded

from railnet.errors import InputError  # noqa: E402

if TYPE_CHECKING:
    from railnet.io.loader import load_topology, load_vehicle
    from railnet.results import Results
    from railnet.scenario import Scenario, load_scenario

__all__ = ["InputError", "Scenario", "load_scenario", "load_topology", "load_vehicle", "simulate"]
__version__ = "0.1.0"


def simulate(scenario: Scenario, **overrides: Any) -> Results:
    """Run ``scenario``; overrides: ``dt_s``, ``until_s``, ``record``. See :mod:`railnet.engine.simulate`."""
    from railnet.engine.simulate import simulate as _simulate

    return _simulate(scenario, **overrides)


def __getattr__(name: str) -> Any:
    """``Scenario`` and ``load_scenario`` from :mod:`railnet.scenario`, ``load_topology`` and ``load_vehicle`` from
    :mod:`railnet.io.loader`, imported when first asked for: importing railnet (or only its input model,
    railnet.model) loads neither the file readers nor the physics, numba or the engine."""
    if name in ("Scenario", "load_scenario"):
        from railnet import scenario

        return getattr(scenario, name)
    if name in ("load_topology", "load_vehicle"):
        from railnet.io import loader

        return getattr(loader, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
