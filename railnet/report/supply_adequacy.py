"""The supply-adequacy section of report.html (and of ``railnet study supply``'s adequacy.html): rating use per
substation, overloads, the protection check, conductor loading and the EN 50163 durations, from summary.json's
``substations``, ``protection``, ``conductors``, ``voltage_limits`` and ``supply_adequacy`` (railnet.supply)."""

from __future__ import annotations

from typing import Any

from railnet.report.htmlparts import collapsed, esc, html_table, note, num


def _mw(x: Any) -> str:
    return num(None if x is None else x / 1e6, ",.2f")


def _pct(x: Any, of: Any) -> str:
    return num(None if x is None or not of else 100.0 * x / of, ",.0f")


def substations_table(s: dict[str, Any]) -> str:
    rows = []
    for sid, f in (s.get("substations") or {}).items():
        if "peak_power_w_15min" not in f:
            continue
        r = f.get("rated_power_w")
        rows.append([esc(sid), num(f.get("groups_in_service"), "d") if f.get("groups_in_service") is not None else "-",
                     _mw(r), _mw(f.get("peak_power_w_1min")), _mw(f.get("peak_power_w_15min")),
                     _pct(f.get("peak_power_w_15min"), r), _mw(f.get("peak_power_w_60min")),
                     num(f.get("overload_s"), ",.0f"), num(f.get("thermal_utilisation_max"), ",.2f"),
                     num(f.get("adequate")), num(f.get("grid_energy_kwh"), ",.0f"), num(f.get("dc_energy_kwh"), ",.0f"),
                     num(f.get("min_busbar_voltage_v"), ",.0f")])
    return html_table(["substation", "groups in service", "rated [MW]", "1-min peak [MW]", "15-min peak [MW]",
                       "15-min peak [% rated]", "60-min peak [MW]", "above rating [s]", "thermal utilisation",
                       "within duty class", "grid energy [kWh]", "busbar energy [kWh]", "min busbar voltage [V]"],
                      rows, "adequacy")


def protection_table(p: dict[str, Any]) -> str:
    rows = []
    for sec in p.get("sections", []):
        for b in sec["breakers"]:
            rows.append([esc(sec["section"]), esc(f"{b['substation']} {b['direction']}"),
                         num(b.get("setting_a"), ",.0f"),
                         num(b.get("max_load_a"), ",.0f"), num(b.get("min_fault_a_both_ends"), ",.0f"),
                         num(b.get("at_km_both_ends"), ",.2f"), num(b.get("min_fault_a_neighbour_out"), ",.0f"),
                         num(b.get("at_km_neighbour_out"), ",.2f"), num(b.get("trips_neighbour_out")),
                         num(b.get("discriminates")), num(sec.get("ok"))])
    return html_table(["feeding section", "breaker", "setting [A]", "highest load [A]",
                       "min fault, both ends [A]", "at km", "min fault, neighbour out [A]", "at km",
                       "trips (neighbour out)", "fault above load", "section ok"], rows, "protection")


def conductors_table(c: dict[str, Any]) -> str:
    rows = []
    for r in c.get("segments", []):
        rows.append([esc(r["track"]), num(r["from_km"], ",.2f"), num(r["to_km"], ",.2f"), esc(r.get("type") or "-"),
                     *[num(r["rms_a"].get(w), ",.0f") for w in ("5min", "15min", "60min")],
                     *[num(r["allowed_a"].get(w), ",.0f") for w in ("5min", "15min", "60min")],
                     num(r.get("max_loading"), ",.2f")])
    return html_table(["track", "from km", "to km", "conductor", "RMS 5 min [A]", "RMS 15 min [A]",
                       "RMS 60 min [A]", "allowed 5 min [A]", "allowed 15 min [A]", "allowed 60 min [A]",
                       "loading"], rows, "conductors")


def voltage_table(v: dict[str, Any]) -> str:
    rows = [[esc(z), *[num(d.get(k), ",.0f") for k in ("above_umax1_s", "above_umax1_beyond_5min_s",
                                                        "below_umin1_s", "below_umin1_beyond_2min_s",
                                                        "below_umin2_s", "above_umax2_s")]]
            for z, d in (v.get("zones") or {}).items()]
    return html_table(["zone", "above Umax1 [train-s]", "beyond 5 min [train-s]", "below Umin1 [train-s]",
                       "beyond 2 min [train-s]", "below Umin2 [train-s]", "above Umax2 [train-s]"], rows, "en50163")


def adequacy_section(s: dict[str, Any]) -> tuple[str, list[str]]:
    """(short part, long collapsed tables) of the section; empty when the run was not assessed."""
    a = s.get("supply_adequacy")
    if not a:
        return "", []
    v = s.get("voltage_limits") or {}
    p = s.get("protection") or {}
    c = s.get("conductors") or {}
    parts = ["<h2>Supply adequacy</h2>",
             "<ul>" + "".join(f"<li>{esc(x)}</li>" for x in a.get("findings", [])) + "</ul>",
             substations_table(s),
             note("Peaks: largest mean busbar power over a sliding window. Thermal utilisation: the largest "
                  "trailing RMS load over a duty point's duration divided by its overload factor (above 1: beyond "
                  "the duty class). Grid energy: at the meter, busbar energy plus the groups' no-load, load and "
                  "rectifier losses (docs/supply.md). Flag mode: nothing was tripped during the run."),
             note(f"Protection: {len(p.get('failing', []))} of {len(p.get('sections', []))} feeding sections fail "
                  f"discrimination (fault resistance {p.get('fault_resistance_ohm', 0):g} ohm); conductors: "
                  f"largest loading {num(c.get('max_loading'), ',.2f')} over {c.get('rated_segments', 0)} rated "
                  f"segments; EN 50163 ({esc(v.get('system', ''))}): "
                  f"{', '.join(v.get('trains_outside_limits', [])[:8]) or 'no train'} outside the limits"
                  + (" ..." if len(v.get("trains_outside_limits", [])) > 8 else "") + ".")]
    long = [collapsed(f"Protection check ({len(p.get('sections', []))} feeding sections)", protection_table(p)),
            collapsed(f"Contact-line loading ({len(c.get('segments', []))} segments)", conductors_table(c)),
            collapsed(f"EN 50163 durations per zone ({len(v.get('zones', {}))} zones)", voltage_table(v))]
    return "\n".join(parts), long
