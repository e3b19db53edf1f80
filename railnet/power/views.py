"""What the rail-potential model (:mod:`railnet.power.rail`) reads of a DC network and writes into one of its
solves, as structural types: the solver builds the rail model, so rail.py names the solver's classes through
these views instead of importing railnet.power.solver (no import circle)."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from railnet.power.network import Matrices


class OptionsView(Protocol):
    """The part of :class:`railnet.power.solver.PowerOptions` the rail model reads."""

    @property
    def simplified(self) -> bool: ...


class PowerNetworkView(Protocol):
    """The part of :class:`railnet.power.solver.PowerNetwork` the rail model reads."""

    options: OptionsView
    track_ids: list[str]
    span_start_m: float  # start of the simplified span [m] (0 when not simplified)
    span_m: float  # length of the simplified span [m] (0 when not simplified)
    m: Matrices

    @property
    def n_nodes(self) -> int: ...


class NetworkStateView(Protocol):
    """The part of :class:`railnet.power.solver.NetworkState` the rail model reads (currents [A]) and fills
    (rail potentials [V] against remote earth)."""

    current_a: np.ndarray
    sub_current_a: np.ndarray
    rail_potential_v: np.ndarray
    rail_sub_potential_v: np.ndarray
    rail_node_potential_v: np.ndarray
    rail_max_abs_v: float | None
