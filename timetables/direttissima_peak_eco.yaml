# Direttissima morning peak with eco braking: timetables/direttissima_peak.yaml, every service braking no harder than
# its electric brake sustains (style braking: eco); everything else the same.
name: direttissima_peak_eco
description: >-
  Frecciarossa 1000 services Firenze SMN - Roma Termini every 5 min in each direction from 07:00 to 10:00 (last departures 09:55), stopping at Roma Tiburtina; 36 services each way.
notes:
  - "ETR 1000 POWER FIGURE: 9.8 MW (traction_power_kw: 9800), the thesis figure of Table 4.2 on this 3 kV DC line."
  - "RUNNING TIMES (ILLUSTRATIVE, not the real Trenitalia timetable): each section's scheduled time is the model's minimum running time (ideal supply, this topology's synthetic profile) plus 6 %, rounded up to 30 s: Firenze SMN - Roma Tiburtina 71 min, 2 min dwell at Roma Tiburtina, Roma Tiburtina - Roma Termini 4 min (77 min in all); the same times towards Firenze. Services FR_HHMM run on track 1 (towards Roma), FRR_HHMM on track 2 (towards Firenze); a pattern's until is exclusive."
  - "SIGNALLING as the topology defines it (ETCS L2 from Rovezzano to Orvieto Sud, 3-aspect blocks elsewhere): signalling enabled."
  - "dt_s 1.0 s, as the timetable-scale runs of issue 8."
  - "ECO BRAKING (style braking: eco, both directions): the drivers brake at the deceleration the ETR 1000's electric brake sustains alone between 30 km/h and its top speed (0.30 m/s2 on level track: 8 MW and 200 kN, railnet.physics.braking) instead of the 0.9 m/s2 service deceleration, so that the braking energy goes through the motors; the section plans spend the rest of each running-time supplement by coasting as before (minimum running times with eco braking: 4056.5 s of the 4260 s to Roma Tiburtina, 238.5 s of the 240 s to Roma Termini; a service whose schedule left less would brake at the service deceleration). docs/validation.md compares the two timetables."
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
      every: 5 min
      style: {braking: eco}
      from: "07:00"
      until: "10:00"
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
