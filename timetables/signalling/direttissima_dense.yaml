# The Direttissima peak made denser, to the capacity of its signalling: an ETR 1000 every 3.5 min each way for an
# hour. The starts at Firenze SMN and Roma Termini are protected (held until the start block and the block beyond
# the exit signal are clear), so the trains that cannot leave on time are held at their origin: delays, never two
# trains on one block. docs/signalling.md reads the run's safety monitor and its held departures.
name: direttissima_dense
description: >-
  Frecciarossa 1000 services Firenze SMN - Roma Termini every 210 s in each direction from 07:00 to 08:00
  (18 each way), stopping at Roma Tiburtina, under the line's ETCS L2 and 3-aspect signalling.
notes:
  - "ETR 1000 POWER FIGURE: 9.8 MW (traction_power_kw: 9800), the thesis figure of Table 4.2 on this 3 kV DC line."
  - "RUNNING TIMES as timetables/direttissima_peak.yaml (ILLUSTRATIVE: the model's minimum running time plus 6 %)."
  - "HEADWAY: 210 s is about the capacity of the conventional ends (2700 m blocks, 3 aspects). Measured (railnet run, dt 1 s): no departure from Firenze SMN is held; from Roma Termini, where a departing train needs about 4.7 min to clear the block beyond the exit signal (km 259.7 - 257.0 at the station's speed limits), 16 of 18 are held by 50-79 s; the trains towards Roma queue behind the 2 min stop at Roma Tiburtina. All 72 arrivals are reached, mean delay 197 s, zero overlaps and SPADs. Every 150 s the same line holds 45 of 48 departures and the delay grows by about 54 s a train (mean 666 s)."
topology: direttissima
dt_s: 1.0
signalling: {enabled: true}
vehicles:
  etr1000:
    file: etr1000
    supply_system: 3kV_DC
    traction_power_kw: 9800
    note: "thesis figure (Table 4.2) on 3 kV; the manufacturer's 3 kV figure is 6.9 MW"
timetable:
  patterns:
    - id: FR
      vehicle: etr1000
      route: "1"
      every: 210 s
      from: "07:00"
      until: "08:00"
      stops:
        - {stop: "Firenze SMN", departure: "0:00:00"}
        - {stop: "Roma Tiburtina", arrival: "1:11:00", departure: "1:13:00"}
        - {stop: "Roma Termini", arrival: "1:17:00"}
      return:
        id: FRR
        route: "2"
        offset: 0 min
        stops:
          - {stop: "Roma Termini", departure: "0:00:00"}
          - {stop: "Roma Tiburtina", arrival: "0:04:00", departure: "0:06:00"}
          - {stop: "Firenze SMN", arrival: "1:17:00"}
