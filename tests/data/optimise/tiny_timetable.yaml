# Two E464 + 5 Vivalto regional services crossing at Bologna San Vitale (a few minutes of the bundled
# rimini_bologna_day pattern, illustrative times): small enough for a CI optimisation test.
name: tiny
topology: rimini_bologna
dt_s: 1.0
vehicles:
  e464: {file: e464_5vivalto, supply_system: 3kV_DC}
timetable:
  services:
    - id: A
      vehicle: e464
      route: "1"
      stops:
        - {stop: "Bologna Centrale", departure: "06:00:00"}
        - {stop: "Bologna San Vitale", arrival: "06:03:30", departure: "06:04:30"}
        - {stop: "San Lazzaro di Savena", arrival: "06:08:00"}
    - id: B
      vehicle: e464
      route: "2"
      stops:
        - {stop: "San Lazzaro di Savena", departure: "06:02:00"}
        - {stop: "Bologna San Vitale", arrival: "06:05:30", departure: "06:06:30"}
        - {stop: "Bologna Centrale", arrival: "06:10:00"}
