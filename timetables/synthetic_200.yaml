# SYNTHETIC 200-train scenario on the synthetic four-track line: fast and stopping services every 4 min each way.
name: synthetic_200
description: >-
  200 services on topologies/synthetic_4track.yaml from 07:00: ETR 1000 fast services every 4 min each way on the
  fast tracks 1/2 (stopping at S05), and E464 + 5 Vivalto stopping services every 4 min each way on the slow tracks
  3/4 (calling at every station); 50 services of each kind and direction.
notes:
  - "SYNTHETIC: a scaling scenario on a synthetic line, not a real timetable."
  - "ETR 1000 POWER FIGURE: 9.8 MW (traction_power_kw: 9800), the thesis figure of Table 4.2 on 3 kV."
  - "RUNNING TIMES: the model's minimum running time (ideal supply) plus 6 % (fast) or 7 % (stopping), rounded up to 30 s; fast: 2 min at S05, 56 min end to end; stopping: 1 min dwell, 1 h 48 min end to end."
  - "No signalling part on the topology: trains are not separated by signals (regular spacing keeps them apart)."
topology: synthetic_4track
dt_s: 1.0
vehicles:
  etr1000:
    file: etr1000
    supply_system: 3kV_DC
    traction_power_kw: 9800
    note: "thesis figure (Table 4.2) on 3 kV; the manufacturer's 3 kV figure is 6.9 MW"
  e464:
    file: e464_5vivalto
    supply_system: 3kV_DC
timetable:
  patterns:
    - id: F
      vehicle: etr1000
      route: "1"
      every: 4 min
      from: "07:00"
      until: "10:20"
      stops:
        - {stop: "S00", departure: "0:00:00"}
        - {stop: "S05", arrival: "0:28:00", departure: "0:30:00"}
        - {stop: "S10", arrival: "0:58:00"}
      return:
        id: FR
        route: "2"
        stops:
          - {stop: "S10", departure: "0:00:00"}
          - {stop: "S05", arrival: "0:28:00", departure: "0:30:00"}
          - {stop: "S00", arrival: "0:58:00"}
    - id: L
      vehicle: e464
      route: "3"
      every: 4 min
      from: "07:02"
      until: "10:22"
      stops:
        - {stop: "S00", departure: "0:00:00"}
        - {stop: "S01", arrival: "0:10:00", departure: "0:11:00"}
        - {stop: "S02", arrival: "0:21:00", departure: "0:22:00"}
        - {stop: "S03", arrival: "0:32:00", departure: "0:33:00"}
        - {stop: "S04", arrival: "0:43:00", departure: "0:44:00"}
        - {stop: "S05", arrival: "0:54:30", departure: "0:55:30"}
        - {stop: "S06", arrival: "1:05:30", departure: "1:06:30"}
        - {stop: "S07", arrival: "1:16:30", departure: "1:17:30"}
        - {stop: "S08", arrival: "1:27:30", departure: "1:28:30"}
        - {stop: "S09", arrival: "1:38:30", departure: "1:39:30"}
        - {stop: "S10", arrival: "1:49:30"}
      return:
        id: LR
        route: "4"
        stops:
          - {stop: "S10", departure: "0:00:00"}
          - {stop: "S09", arrival: "0:10:00", departure: "0:11:00"}
          - {stop: "S08", arrival: "0:21:00", departure: "0:22:00"}
          - {stop: "S07", arrival: "0:32:30", departure: "0:33:30"}
          - {stop: "S06", arrival: "0:43:30", departure: "0:44:30"}
          - {stop: "S05", arrival: "0:54:30", departure: "0:55:30"}
          - {stop: "S04", arrival: "1:05:30", departure: "1:06:30"}
          - {stop: "S03", arrival: "1:16:30", departure: "1:17:30"}
          - {stop: "S02", arrival: "1:27:30", departure: "1:28:30"}
          - {stop: "S01", arrival: "1:38:30", departure: "1:39:30"}
          - {stop: "S00", arrival: "1:49:30"}
