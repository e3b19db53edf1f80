"""Candidate sites and device options of the storage optimiser, and the storage devices they become.

A **site** is a substation busbar (``SSE05``) or a km point of one track (``1:62.3``: track 1 at km 62.3). An
**option** is a device kind and size: ``battery`` and ``supercap`` sized by usable energy [kWh] with a converter
rating [MW]; ``reversible`` (an inverting substation) sized by its power rating [MW].

Device models (railnet.model.storage, railnet.power.storage):

- battery: the thesis's Li-ion pack (1010 cells in series, 4 stacks, 3700 V nominal; 784 kWh with 53 Ah cells),
  its cell capacity scaled to the size; the size is the nominal energy E = V0 C0 (Eq 4.3).
- supercap: a bank between 900 V and 1800 V (an assumption: a DC/DC converter couples it to the line), the
  capacitance giving the size as usable energy C (Vmax^2 - Vmin^2) / 2, ESR 10 mOhm (assumed).
- reversible: the substation's rectifier paralleled by an inverter returning braking energy to the AC grid. The
  bundled network has ``reversible: true`` substations, but without a power rating of the return path; so the
  inverter is modelled as a storage converter at the busbar that only absorbs (discharge power 0) above the
  charge threshold (no-load + 100 V), within its rating, with the inverter efficiency as converter efficiency,
  into an ideal sink (a lossless battery too large for its SOC to move). The energy it stores is the energy
  returned to the grid, so the substations' energy net of storage (railnet.analysis.energy) counts it as saved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from railnet.errors import InputError, Problem
from railnet.model.storage import StorageDevice, storage_problems

KINDS = ("battery", "supercap", "reversible")
BATTERY_CELLS, BATTERY_STACKS, BATTERY_V0 = 1010, 4, 3700.0  # the thesis pack (4.3, 4.6)
SUPERCAP_VMIN_V, SUPERCAP_VMAX_V, SUPERCAP_ESR_OHM = 900.0, 1800.0, 0.01
SINK_CELL_AH, SINK_STACKS = 100_000.0, 100  # 37 GWh at 3700 V: a reversible substation's sink
DEFAULT_SIZES: dict[str, list[tuple[float, float]]] = {  # (energy kWh, power MW); reversible: (0, MW)
    "battery": [(392.2, 2.0), (784.4, 4.0)], "supercap": [(20.0, 3.0)], "reversible": [(0.0, 2.0), (0.0, 4.0)]}


@dataclass(frozen=True)
class Site:
    """A candidate site: ``substation`` id, or ``track`` + ``km``; ``label`` as the user wrote it."""

    label: str
    substation: str | None = None
    track: str | None = None
    km: float | None = None


@dataclass(frozen=True)
class Option:
    """A device kind and size: usable energy [kWh] (0 for reversible) and power rating [W]."""

    kind: str
    energy_kwh: float
    power_w: float

    @property
    def label(self) -> str:
        if self.kind == "reversible":
            return f"reversible {self.power_w / 1e6:g} MW"
        return f"{self.kind} {self.energy_kwh:g} kWh / {self.power_w / 1e6:g} MW"


def parse_sites(text: str, topology: Any, option: str = "--candidates") -> list[Site]:
    """Sites from ``SSE05,1:62.3,...`` checked against the line (ids, tracks, electrified extents)."""
    el = topology.line.electrical
    if el is None:
        raise InputError(Problem(option, "", f"{topology.name} has no electrical part: no site for storage"))
    subs = [s.id for s in el.substations]
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        raise InputError(Problem(option, "", f"give at least one site: a substation id ({', '.join(subs[:4])}, "
                                             "...) or TRACK:KM"))
    sites: list[Site] = []
    problems: list[Problem] = []
    for x in items:
        if ":" in x:
            track, _, km_s = x.partition(":")
            try:
                km = float(km_s)
            except ValueError:
                problems.append(Problem(option, "", f"{x!r}: expected TRACK:KM with KM a number"))
                continue
            if not math.isfinite(km):
                problems.append(Problem(option, "", f"{x!r}: km must be a finite number"))
                continue
            sites.append(Site(x, track=track.strip(), km=km))
        elif x in subs:
            sites.append(Site(x, substation=x))
        else:
            problems.append(Problem(option, "", f"unknown substation {x!r}, expected one of {subs} or TRACK:KM"))
    labels = [s.label for s in sites]
    for i, s in enumerate(sites):
        if labels.index(s.label) != i:
            problems.append(Problem(option, "", f"{s.label!r} is listed twice"))
    probe = [StorageDevice.model_validate({"id": f"probe{i}", "battery": {}, **_place(s)})
             for i, s in enumerate(sites)]
    extents = {t: el.extent_km(t, topology.line.length_km) for t in topology.track_ids}
    for path, msg in storage_problems(probe, topology.track_ids, topology.line.length_km, subs, extents):
        k = int(path.split("[")[1].split("]")[0])
        problems.append(Problem(option, "", f"{sites[k].label!r}: {msg}"))
    if problems:
        raise InputError(problems)
    return sites


def parse_kinds(text: str) -> list[str]:
    """Kinds from ``battery,supercap,reversible``."""
    kinds = [k.strip() for k in text.split(",") if k.strip()]
    bad = [k for k in kinds if k not in KINDS]
    if bad or not kinds:
        raise InputError(Problem("--kinds", "", f"expected a comma list of {', '.join(KINDS)}, got {text!r}"))
    return list(dict.fromkeys(kinds))


def parse_sizes(specs: list[str], kinds: list[str]) -> list[Option]:
    """Options from ``--sizes`` entries ``KIND=SIZE[/MW],SIZE[/MW]...`` (SIZE in kWh; for reversible: MW), with
    :data:`DEFAULT_SIZES` for kinds not given."""
    given: dict[str, list[tuple[float, float]]] = {}
    for spec in specs:
        kind, eq, rest = spec.partition("=")
        kind = kind.strip()
        if not eq or kind not in KINDS:
            raise InputError(Problem("--sizes", "", f"expected KIND=SIZE[/MW],... with KIND one of {KINDS}, got "
                                                    f"{spec!r}"))
        out = []
        for item in [x.strip() for x in rest.split(",") if x.strip()]:
            a, _, b = item.partition("/")
            try:
                vals = [float(a)] + ([float(b)] if b else [])
            except ValueError:
                raise InputError(Problem("--sizes", "", f"{kind}: {item!r} is not a number")) from None
            if not all(math.isfinite(v) and v > 0 for v in vals):
                raise InputError(Problem("--sizes", "", f"{kind}: sizes must be finite and > 0, got {item!r}"))
            if kind == "reversible":
                if b:
                    raise InputError(Problem("--sizes", "", f"reversible: give the power rating in MW only, got "
                                                            f"{item!r}"))
                out.append((0.0, vals[0]))
            else:
                default_mw = DEFAULT_SIZES[kind][-1][1]
                out.append((vals[0], vals[1] if b else default_mw))
        if not out:
            raise InputError(Problem("--sizes", "", f"{kind}: no size given"))
        given[kind] = out
    for k in given:
        if k not in kinds:
            raise InputError(Problem("--sizes", "", f"sizes given for {k!r}, which is not in --kinds"))
    return [Option(k, e, mw * 1e6) for k in kinds for e, mw in given.get(k, DEFAULT_SIZES[k])]


def _place(site: Site) -> dict[str, Any]:
    if site.substation is not None:
        return {"substation": site.substation}
    return {"track": site.track, "km": site.km}


def device_doc(device_id: str, site: Site, opt: Option, inverter_efficiency: float = 0.97) -> dict[str, Any]:
    """The ``storage:`` entry of one device (a plain dict, as a scenario file holds it)."""
    doc: dict[str, Any] = {"id": device_id, **_place(site)}
    if opt.kind == "battery":
        cell_ah = opt.energy_kwh * 1000.0 / (BATTERY_V0 * BATTERY_STACKS)
        doc["battery"] = {"cells_series": BATTERY_CELLS, "stacks_parallel": BATTERY_STACKS,
                          "cell_capacity_ah": cell_ah, "nominal_voltage_v": BATTERY_V0}
        doc["converter"] = {"rated_power_w": opt.power_w}
    elif opt.kind == "supercap":
        c_f = 2.0 * opt.energy_kwh * 3.6e6 / (SUPERCAP_VMAX_V**2 - SUPERCAP_VMIN_V**2)
        doc["supercapacitor"] = {"capacitance_f": c_f, "esr_ohm": SUPERCAP_ESR_OHM, "v_min_v": SUPERCAP_VMIN_V,
                                 "v_max_v": SUPERCAP_VMAX_V, "soc_initial": 0.5}
        doc["converter"] = {"rated_power_w": opt.power_w}
    else:  # an inverter into an ideal sink: absorbs only, with the inverter's efficiency
        doc["battery"] = {"cells_series": BATTERY_CELLS, "stacks_parallel": SINK_STACKS,
                          "cell_capacity_ah": SINK_CELL_AH, "cell_series_ohm": 0.0, "efficiency": 1.0}
        doc["converter"] = {"rated_power_w": opt.power_w, "discharge_power_w": 0.0,
                            "efficiency": inverter_efficiency}
    return doc


def device_id(site: Site, opt: Option) -> str:
    """A device id safe for the model (letters, digits, ``_``): ``opt_``, kind and site (the prefix keeps it apart
    from the scenario's own devices under ``--keep-storage``)."""
    tag = {"battery": "B", "supercap": "SC", "reversible": "INV"}[opt.kind]
    return f"opt_{tag}_{''.join(c if c.isalnum() else '_' for c in site.label)}"
