# Bologna - Rimini regional day: E464 + 5 Vivalto every hour each way, all stops (32 services).
name: rimini_bologna_day
description: >-
  Regionale services Bologna Centrale - Rimini at a regular 60 min interval in each direction from 06:00 (last
  departures 21:00), calling at every passenger station; 16 services each way.
notes:
  - "E464 + 5 Vivalto (350 t, Table 4.1 traction curve), as timetables/single/e464_rimini_bologna.yaml."
  - "STOPPING PATTERN: every passenger station of the topology (17 intermediate stops); Forli Villanova is a timing point (substation site), passed."
  - "RUNNING TIMES (ILLUSTRATIVE, not the real Trenitalia timetable): each section's scheduled time is the model's minimum running time (ideal supply) plus 7 %, rounded up to 30 s; dwell 2 min at Imola, Faenza, Forli and Cesena, 1 min elsewhere (minimum dwell 30 s). 1 h 42 min Bologna Centrale - Rimini, 1 h 42 min back."
  - "The topology has no signalling part: trains are not separated by signals (the hourly pattern keeps them far apart)."
topology: rimini_bologna
dt_s: 1.0
vehicles:
  e464:
    file: e464_5vivalto
    supply_system: 3kV_DC
timetable:
  patterns:
    - id: R
      vehicle: e464
      route: "1"
      every: 60 min
      from: "06:00"
      until: "22:00"
      stops:
        - {stop: "Bologna Centrale", departure: "0:00:00"}
        - {stop: "Bologna San Vitale", arrival: "0:03:30", departure: "0:04:30"}
        - {stop: "San Lazzaro di Savena", arrival: "0:08:00", departure: "0:09:00"}
        - {stop: "Ozzano dell'Emilia", arrival: "0:13:30", departure: "0:14:30"}
        - {stop: "Varignana", arrival: "0:17:30", departure: "0:18:30"}
        - {stop: "Castel San Pietro Terme", arrival: "0:23:00", departure: "0:24:00"}
        - {stop: "Imola", arrival: "0:30:30", departure: "0:32:30"}
        - {stop: "Castel Bolognese-Riolo Terme", arrival: "0:37:30", departure: "0:38:30"}
        - {stop: "Faenza", arrival: "0:43:30", departure: "0:45:30"}
        - {stop: "Forli", arrival: "0:54:00", departure: "0:56:00"}
        - {stop: "Villa Selva", arrival: "1:00:00", departure: "1:01:00"}
        - {stop: "Forlimpopoli-Bertinoro", arrival: "1:03:30", departure: "1:04:30"}
        - {stop: "Cesena", arrival: "1:11:30", departure: "1:13:30"}
        - {stop: "Gambettola", arrival: "1:18:30", departure: "1:19:30"}
        - {stop: "Savignano sul Rubicone", arrival: "1:24:00", departure: "1:25:00"}
        - {stop: "Santarcangelo di Romagna", arrival: "1:29:00", departure: "1:30:00"}
        - {stop: "Santa Giustina di Romagna", arrival: "1:32:30", departure: "1:33:30"}
        - {stop: "Rimini Fiera", arrival: "1:37:00", departure: "1:38:00"}
        - {stop: "Rimini", arrival: "1:42:00"}
      return:
        id: RR
        route: "2"
        stops:
          - {stop: "Rimini", departure: "0:00:00"}
          - {stop: "Rimini Fiera", arrival: "0:04:00", departure: "0:05:00"}
          - {stop: "Santa Giustina di Romagna", arrival: "0:08:30", departure: "0:09:30"}
          - {stop: "Santarcangelo di Romagna", arrival: "0:12:00", departure: "0:13:00"}
          - {stop: "Savignano sul Rubicone", arrival: "0:17:00", departure: "0:18:00"}
          - {stop: "Gambettola", arrival: "0:22:30", departure: "0:23:30"}
          - {stop: "Cesena", arrival: "0:28:30", departure: "0:30:30"}
          - {stop: "Forlimpopoli-Bertinoro", arrival: "0:37:30", departure: "0:38:30"}
          - {stop: "Villa Selva", arrival: "0:41:00", departure: "0:42:00"}
          - {stop: "Forli", arrival: "0:46:00", departure: "0:48:00"}
          - {stop: "Faenza", arrival: "0:56:30", departure: "0:58:30"}
          - {stop: "Castel Bolognese-Riolo Terme", arrival: "1:03:30", departure: "1:04:30"}
          - {stop: "Imola", arrival: "1:09:30", departure: "1:11:30"}
          - {stop: "Castel San Pietro Terme", arrival: "1:18:00", departure: "1:19:00"}
          - {stop: "Varignana", arrival: "1:23:30", departure: "1:24:30"}
          - {stop: "Ozzano dell'Emilia", arrival: "1:27:30", departure: "1:28:30"}
          - {stop: "San Lazzaro di Savena", arrival: "1:33:00", departure: "1:34:00"}
          - {stop: "Bologna San Vitale", arrival: "1:37:30", departure: "1:38:30"}
          - {stop: "Bologna Centrale", arrival: "1:42:00"}
