# Two ETR 1000 Firenze SMN -> Roma Termini, 4 minutes apart, under ETCS L2 / conventional signalling, with a
# temporary speed restriction that the second train meets (thesis 4.5: dynamic constraints of the signalling).
name: direttissima_headway
description: >-
  Two ETR 1000 on track 1, 240 s apart, under the Direttissima's mixed signalling; a 120 km/h temporary speed
  restriction km 80-85 from t = 1420 s to t = 2100 s, set after FR1 has cleared it: only FR2 meets it.
notes:
  - "ETR 1000 POWER FIGURE: 9.8 MW (traction_power_kw: 9800), the thesis figure of Table 4.2 on 3 kV."
  - "Block lengths and the speed restriction are illustrative; see the topology's signalling notes."
  - "Timing: without the restriction FR1's head reaches km 80 at t = 1323 s and its tail leaves km 85 at 1398 s; FR2's head reaches km 80 at 1563 s (ideal-supply run). From 1420 s FR2 is about 10 km before the restriction."
topology: direttissima
dt_s: 0.5
vehicles:
  etr1000: {file: etr1000, supply_system: 3kV_DC, traction_power_kw: 9800,
            note: "thesis figure (Table 4.2) on 3 kV; the manufacturer's 3 kV figure is 6.9 MW"}
signalling:
  enabled: true
  driver: {reaction_s: 1.5}
  constraints:
    - {kind: speed_restriction, track: "1", from_km: 80.0, to_km: 85.0, speed_kmh: 120, from_s: 1420, until_s: 2100}
runs:
  - id: FR1
    vehicle: etr1000
    track: "1"
    depart_s: 0
    profile: {kind: timetable, from: Firenze SMN, to: Roma Termini}
  - id: FR2
    vehicle: etr1000
    track: "1"
    depart_s: 240
    profile: {kind: timetable, from: Firenze SMN, to: Roma Termini}
