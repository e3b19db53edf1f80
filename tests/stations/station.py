"""The bundled station area and its kinds of itineraries (for the tests)."""

from __future__ import annotations

from functools import lru_cache

from railnet.io.loader import load_topology
from railnet.model.stationgraph import StationGraph
from railnet.paths import topologies_dir
from railnet.stations.itinerary import CompiledItinerary, ItineraryStop, compile_itinerary

KINDS = ("through_ew", "through_we", "terminating", "turnback")


@lru_cache(maxsize=1)
def station() -> StationGraph:
    return load_topology(topologies_dir() / "firenze_station.yaml").station_graph


def itinerary(kind: str, platform: int, length_m: float, vmax_mps: float, dwell_s: float = 60.0,
              sched_dep_s: float = float("nan")) -> CompiledItinerary:
    g = station()
    k = platform
    stop = [ItineraryStop(str(k), dwell_s, departure_s=sched_dep_s)]
    if kind == "through_ew":  # leaving at a boundary: run out one train length (as station runs do)
        return compile_itinerary(g, g.path_by_signals(["EE", f"X{k}W", "BW"]), stop, length_m, vmax_mps,
                                 runout_m=length_m)
    if kind == "through_we":
        return compile_itinerary(g, g.path_by_signals(["EW", f"X{k}E", "BE"]), stop, length_m, vmax_mps,
                                 runout_m=length_m)
    if kind == "terminating":
        return compile_itinerary(g, g.path_by_signals(["EE", f"X{k}W"]), [], length_m, vmax_mps,
                                 end_platform=str(k))
    return compile_itinerary(g, g.path_by_signals([f"X{k}E", "BE"]), [], length_m, vmax_mps,
                             start_platform=str(k), runout_m=length_m)
