"""Generator of a through-station track graph like thesis Fig 5.1 (the bundled station area is written by it).

Six through platform tracks between two throats. Sections run west -> east (``up``, towards the Direttissima's
increasing km). Each throat has two approach tracks joined by two crossovers one after the other, so that the
inbound approach reaches every platform and every platform reaches the outbound approach: from the east
(the Direttissima: inbound on track 2 ``DE2``, outbound on track 1 ``DE1``) and from the west (a line not
modelled here: inbound ``DW1``, outbound ``DW2``). Throat track 1 fans out to platforms 1-3, throat track 2 to
platforms 4-6, through two-switch ladders. Signals: an entry signal on each inbound approach, exit signals at
both ends of every platform, a block signal near each outbound approach's outer end. Crossovers and the short
pieces between switches carry no signals (flank protection applies to them). Contact lines: four electrical
sections (the throats W and E, platforms 1-3 PA, platforms 4-6 PB) each fed from the station's substation, the
east throat also through the Direttissima's contact lines.
"""

from __future__ import annotations

from typing import Any


def through_station(approach_m: float = 1500.0, throat_m: float = 150.0, crossover_m: float = 85.0,
                    ladder_m: float = 60.0, platform_m: float = 450.0, east_km: float = 0.0) -> dict[str, Any]:
    """The ``track_graph`` mapping of the station (file units)."""
    secs: list[dict[str, Any]] = []
    sig: list[dict[str, Any]] = []

    def sec(id_: str, length: float, v: float, el: str, grad: float = 0.0) -> None:
        secs.append({"id": id_, "length_m": length, "speed_limit_kmh": v, "electrical_section": el,
                     "gradient_permille": grad})

    for k in range(1, 7):
        sec(f"P{k}", platform_m, 60.0, "PA" if k <= 3 else "PB")
        sig.append({"id": f"X{k}E", "section": f"P{k}", "offset_m": platform_m - 10.0, "direction": "up",
                    "kind": "exit"})
        sig.append({"id": f"X{k}W", "section": f"P{k}", "offset_m": 10.0, "direction": "down", "kind": "exit"})
    for side, grad in (("W", -1.5), ("E", 2.0)):  # per mille, synthetic: the line climbs away to the east
        for t in ("1", "2"):
            sec(f"D{side}{t}", approach_m, 100.0, side, grad)
            sec(f"T{side}{t}", throat_m, 80.0, side)
            sec(f"K{side}{t}", ladder_m, 60.0, side)
        sec(f"C{side}a", crossover_m, 60.0, side)
        sec(f"C{side}b", crossover_m, 60.0, side)
    # the pieces between the two crossovers: the longer one spans the other (crossovers one after the other)
    sec("ME1", 40.0 + 2 * 80.0, 80.0, "E")
    sec("ME2", 40.0, 80.0, "E")
    sec("MW1", 40.0, 80.0, "W")
    sec("MW2", 40.0 + 2 * 80.0, 80.0, "W")

    def w(id_: str, stem: str, straight: str, diverging: str, v: float) -> dict[str, Any]:
        return {"id": id_, "stem": stem, "straight": straight, "diverging": diverging, "diverging_speed_kmh": v}

    sw = [w("XE1a", "DE1:start", "ME1:end", "CEb:end", 60), w("XE1b", "TE1:end", "ME1:start", "CEa:start", 60),
          w("XE2a", "ME2:start", "TE2:end", "CEa:end", 60), w("XE2b", "ME2:end", "DE2:start", "CEb:start", 60),
          w("XW1a", "MW1:end", "TW1:start", "CWa:start", 60), w("XW1b", "MW1:start", "DW1:end", "CWb:end", 60),
          w("XW2a", "DW2:end", "MW2:start", "CWb:start", 60), w("XW2b", "TW2:start", "MW2:end", "CWa:end", 60)]
    # ladders: T -> (P1 | K -> (P2 | P3)) and T -> (P6 | K -> (P5 | P4))
    for side, near, far in (("E", "start", "end"), ("W", "end", "start")):
        for t, (a, b, c) in (("1", (1, 2, 3)), ("2", (6, 5, 4))):
            sw.append(w(f"L{side}{t}a", f"T{side}{t}:{near}", f"P{a}:{far}", f"K{side}{t}:{far}", 30))
            sw.append(w(f"L{side}{t}b", f"K{side}{t}:{near}", f"P{b}:{far}", f"P{c}:{far}", 30))
    sig += [{"id": "EE", "section": "DE2", "offset_m": 150.0, "direction": "down", "kind": "main"},
            {"id": "BE", "section": "DE1", "offset_m": approach_m - 100.0, "direction": "up", "kind": "block"},
            {"id": "EW", "section": "DW1", "offset_m": approach_m - 150.0, "direction": "up", "kind": "main"},
            {"id": "BW", "section": "DW2", "offset_m": 100.0, "direction": "down", "kind": "block"}]
    bounds = [{"id": f"East{t}", "port": f"DE{t}:end", "track": t, "km": east_km, "line_towards": "increasing"}
              for t in ("1", "2")]
    bounds += [{"id": f"West{t}", "port": f"DW{t}:start"} for t in ("1", "2")]
    plats = [{"id": str(k), "section": f"P{k}", "from_m": 25.0, "to_m": platform_m - 25.0} for k in range(1, 7)]
    # contact lines: four electrical sections (W and E throats with their approaches, PA = platforms 1-3,
    # PB = platforms 4-6) separated by section insulators where the ladders meet the platform tracks; the east
    # throat continues into the Direttissima's contact lines at km 0; the station's substation feeds each platform
    # track (a feeder cable per track of the group) and each throat (values as the line's: 3700 V behind
    # 0.09 ohm, thesis Table 4.2)
    elec = {"contact_line_ohm_per_km": 0.05,
            "substations": [{"id": "SSE_FI", "voltage_v": 3700.0, "resistance_ohm": 0.09}],
            "feeders": [{"id": f"F_P{k}", "substation": "SSE_FI", "section": f"P{k}", "offset_m": platform_m / 2,
                         "resistance_ohm": 0.02} for k in range(1, 7)]
            + [{"id": "F_W", "substation": "SSE_FI", "section": "TW1", "offset_m": throat_m / 2,
                "resistance_ohm": 0.02},
               {"id": "F_E", "substation": "SSE_FI", "section": "TE1", "offset_m": throat_m / 2,
                "resistance_ohm": 0.02}]}
    return {"sections": secs, "switches": sw, "boundaries": bounds, "signals": sig, "platforms": plats,
            "electrical": elec}
