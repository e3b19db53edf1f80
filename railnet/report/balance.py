"""The energy balance of a run as rows (label, kWh, note), shared by the terminal table of ``railnet run`` and the
HTML report. Figures come from summary.json ``energy_kwh`` and ``energy_kwh_net`` (docs/outputs.md)."""

from __future__ import annotations

from collections import Counter
from typing import Any

# (section, label, key of energy_kwh, note)
ROWS: tuple[tuple[str, str, str, str], ...] = (
    ("supply", "substations gave", "substations", "energy out of the substations' sources"),
    ("supply", "returned to the grid", "grid_return", "reversible substations"),
    ("supply", "substation losses", "substation_losses", "equivalent resistances"),
    ("supply", "line losses", "line_losses", "contact line and rails"),
    ("storage", "storage charged from the line", "storage_charge", "at the converters' line terminals"),
    ("storage", "storage discharged to the line", "storage_discharge", ""),
    ("storage", "storage losses", "storage_losses", "converters and devices"),
    ("storage", "change of stored energy", "storage_stored_change", "+ ends fuller, - ends emptier"),
    ("storage", "substations net of storage", "substations_net",
     "substations - grid return - change of stored energy"),
    ("trains", "drawn at the pantographs", "traction", "traction and auxiliaries"),
    ("trains", "regenerated into the line", "regen_to_line", "returned at the pantographs"),
    ("trains", "auxiliaries", "aux", "part of the drawn energy"),
    ("trains", "burnt in the rheostats", "rheostat", "regeneration the line could not take"),
    ("trains", "mechanical (pneumatic) braking", "mech_brake", ""),
    ("trains", "traction curtailed", "curtailed", "demanded but not supplied"),
    ("check", "residual of the electrical ledger", "residual", "~0"),
)


def kwh_text(kwh: float) -> str:
    """kWh to one decimal, thousands separated; round-off shows as 0.0 (never -0.0)."""
    return f"{kwh:,.1f}" if abs(kwh) >= 0.05 else "0.0"


def balance_rows(summary: dict[str, Any]) -> list[tuple[str, str, float, str]]:
    """``[(section, label, kWh, note)]`` for the keys the run has; storage rows only for runs with storage."""
    e = {**(summary.get("energy_kwh") or {}), **(summary.get("energy_kwh_net") or {})}
    has_storage = bool(summary.get("storage"))
    out = []
    for section, label, key, note in ROWS:
        if key not in e or (section == "storage" and not has_storage):
            continue
        out.append((section, label, float(e[key]), note))
    return out


def print_energy_balance(summary: dict[str, Any], out_dir: Any) -> None:
    """Print the run's energy balance as a rich table (stdout) with one line naming the results directory."""
    from rich.console import Console
    from rich.table import Table

    s = summary
    console = Console(markup=False, emoji=False, highlight=False)
    console.print(f"{s.get('scenario', '')}: {s.get('simulated_s', 0.0):.1f} s simulated in {s.get('steps', 0)} "
                  f"steps ({s.get('supply', '')})")
    t = Table()
    notes = console.width >= 100  # the explanations only where they fit on one line
    t.add_column("energy balance")
    t.add_column("kWh", justify="right")
    if notes:
        t.add_column("")
    last = None
    for section, label, kwh, note in balance_rows(s):
        if last is not None and section != last:
            t.add_section()
        last = section
        t.add_row(label, kwh_text(kwh), *([note] if notes else []))
    console.print(t)
    solver = s.get("solver") or {}
    if solver.get("non_converged_steps") or solver.get("curtailed_steps"):
        console.print(f"solver: {solver.get('non_converged_steps', 0)} non-converged steps, "
                      f"{solver.get('curtailed_steps', 0)} steps with curtailed traction")
    for line in traffic_lines(s):
        console.print(line)
    console.print(f"results in {out_dir}")


def traffic_lines(summary: dict[str, Any]) -> list[str]:
    """Terminal lines on what the traffic did: trains that shared track, the signalling's figures (held
    departures, SPADs, interventions, smallest gap), and stalled trains by cause."""
    from railnet.engine.safety import safety_warning

    out = []
    sf = summary.get("safety") or {}
    warn = safety_warning(sf) if sf else None
    if warn:
        out.append(warn)
    if sf.get("signalled"):
        gap = sf.get("min_gap_m")
        out.append(f"signalling: {sf.get('held_departures', 0)} departures held at their start, "
                   f"{sf.get('spads', 0)} SPADs, {sf.get('eb_interventions', 0)} EB and "
                   f"{sf.get('sb_interventions', 0)} SB interventions, smallest gap between trains "
                   + ("-" if gap is None else f"{gap:.0f} m"))
    stalled = summary.get("stalled_trains") or []
    if stalled:
        causes = Counter(x.get("cause", "traction") for x in stalled)
        text = ", ".join(f"{k} {v}" for k, v in sorted(causes.items()))
        out.append(f"{len(stalled)} trains stalled ({text}): see stalled_trains in summary.json")
    return out
