# Mutation-suite input (tests/hardening/mutation.py): a GTFS feed on the bundled Direttissima.
name: gtfs
topology: direttissima
dt_s: 1.0
vehicles:
  etr1000: {file: etr1000, supply_system: 3kV_DC}
timetable:
  gtfs:
    path: feed
    date: "2026-12-15"
    vehicle: etr1000
    tracks: {"0": "1", "1": "2"}
    stops: {RMT: Roma Termini}
