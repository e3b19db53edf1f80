# SYNTHETIC four-track 200 km line, 3 kV DC, for scaling studies (not a real line).
name: Synthetic 4-track
description: >-
  A synthetic 200 km four-track 3 kV DC line: fast tracks 1 (increasing km) and 2 (decreasing km), slow
  tracks 3 (increasing) and 4 (decreasing), eleven stations every 20 km, substations every 15 km feeding all
  four tracks, paralleling posts midway in every span. Built for timetable-scale and network-scaling runs.
notes:
  - "SYNTHETIC: every figure in this file is made up to be plausible, in the style of topologies/direttissima.yaml; no real line is modelled. Use it for scaling and method studies, not for site results."
  - "Tracks: 1 and 3 run towards increasing km, 2 and 4 towards decreasing km. Fast services use 1/2 (250 km/h between the station throats), stopping services 3/4 (160 km/h limit, track override)."
  - "Stations S00 (km 0) to S10 (km 200) every 20 km; stopping points 0.15 km beyond the station km in the running direction, at the termini the head stands 0.1 km inside the line."
  - "Gradients: a gentle synthetic profile within +-6 per mille; curves: radii 3000-6000 m on the open line, 1000 m in the station throats."
  - "ELECTRICAL (as the Direttissima, thesis Table 4.2): substations 3700 V no-load behind 0.09 ohm, non-reversible, each feeding all four tracks; contact line 0.05 ohm/km per track. 14 substations every 15 km from km 2.5 to km 197.5 (13 spans)."
  - "PARALLELING POSTS: one midway in every span bonding all four tracks through 0.001 ohm."
  - "RATINGS ARE ESTIMATES (RFI does not publish them per site): every substation two transformer + 12-pulse rectifier groups of 5400 kW (a usual RFI 3 kV DC group size), duty class VI (heavy traction: 150 % for 2 h, 300 % for 1 min after rated load, docs/supply.md); losses per group 12 kW no-load, 50 kW transformer load loss and 10 kW rectifier conduction loss at rated load (about 1.3 % in all, typical of the size); feeder breakers set at 4500 A on every track (above the largest current an ETR 1000 draws in the bundled peak, 4.1 kA); contact line CL540 (2 x 150 mm2 contact wires + 2 x 120 mm2 catenary wires, copper) rated 2400 A continuous and 3600 A for 5 min (copper at 80 degC in still air, estimated)."
length_km: 200.0
tracks:
  - {id: "1", direction: increasing}
  - {id: "2", direction: decreasing}
  - {id: "3", direction: increasing, speed_limits: [[0.0, 100], [1.5, 160], [198.5, 100]]}
  - {id: "4", direction: decreasing, speed_limits: [[0.0, 100], [1.5, 160], [198.5, 100]]}
speed_limits: [[0.0, 100], [1.5, 160], [4.0, 250], [196.0, 160], [198.5, 100]]
# SYNTHETIC [from_km, per mille], + uphill towards increasing km
gradients: [[0.0, 0.0], [5.0, 3.0], [18.0, -2.0], [30.0, 5.0], [42.0, 1.0], [55.0, -4.0], [68.0, 0.0], [80.0, 6.0], [90.0, 2.0], [102.0, -3.5], [115.0, -1.0], [128.0, 4.0], [140.0, 0.5], [152.0, -5.0], [165.0, -1.5], [178.0, 2.5], [190.0, 0.0]]
curves:
  - {from_km: 0.3, to_km: 1.2, radius_m: 1000}
  - {from_km: 12.0, to_km: 14.5, radius_m: 4500}
  - {from_km: 32.0, to_km: 34.5, radius_m: 6000}
  - {from_km: 52.0, to_km: 54.5, radius_m: 3000}
  - {from_km: 72.0, to_km: 74.5, radius_m: 4500}
  - {from_km: 92.0, to_km: 94.5, radius_m: 6000}
  - {from_km: 112.0, to_km: 114.5, radius_m: 3000}
  - {from_km: 132.0, to_km: 134.5, radius_m: 4500}
  - {from_km: 152.0, to_km: 154.5, radius_m: 6000}
  - {from_km: 172.0, to_km: 174.5, radius_m: 3000}
  - {from_km: 198.8, to_km: 199.7, radius_m: 1000}
stations:
  - {name: S00, km: 0.0, stops: {"1": 0.40, "3": 0.40, "2": 0.10, "4": 0.10}}
  - {name: S01, km: 20.0, stops: {"1": 20.15, "3": 20.15, "2": 19.85, "4": 19.85}}
  - {name: S02, km: 40.0, stops: {"1": 40.15, "3": 40.15, "2": 39.85, "4": 39.85}}
  - {name: S03, km: 60.0, stops: {"1": 60.15, "3": 60.15, "2": 59.85, "4": 59.85}}
  - {name: S04, km: 80.0, stops: {"1": 80.15, "3": 80.15, "2": 79.85, "4": 79.85}}
  - {name: S05, km: 100.0, stops: {"1": 100.15, "3": 100.15, "2": 99.85, "4": 99.85}}
  - {name: S06, km: 120.0, stops: {"1": 120.15, "3": 120.15, "2": 119.85, "4": 119.85}}
  - {name: S07, km: 140.0, stops: {"1": 140.15, "3": 140.15, "2": 139.85, "4": 139.85}}
  - {name: S08, km: 160.0, stops: {"1": 160.15, "3": 160.15, "2": 159.85, "4": 159.85}}
  - {name: S09, km: 180.0, stops: {"1": 180.15, "3": 180.15, "2": 179.85, "4": 179.85}}
  - {name: S10, km: 200.0, stops: {"1": 199.90, "3": 199.90, "2": 199.60, "4": 199.60}}
electrical:
  contact_line_ohm_per_km: 0.05
  substations:
    - {id: SSE01, km: 2.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE02, km: 17.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE03, km: 32.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE04, km: 47.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE05, km: 62.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE06, km: 77.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE07, km: 92.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE08, km: 107.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE09, km: 122.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE10, km: 137.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE11, km: 152.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE12, km: 167.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE13, km: 182.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
    - {id: SSE14, km: 197.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2", "3", "4"]}
  paralleling_posts:
    - {id: PP01, km: 10.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP02, km: 25.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP03, km: 40.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP04, km: 55.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP05, km: 70.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP06, km: 85.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP07, km: 100.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP08, km: 115.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP09, km: 130.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP10, km: 145.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP11, km: 160.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP12, km: 175.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
    - {id: PP13, km: 190.0, resistance_ohm: 0.001, tracks: ["1", "2", "3", "4"]}
  # Ratings and protection: ESTIMATES (see notes, RATINGS); checked after a run by railnet.supply.
  ratings:
    substations:
      default:
        groups:
          - {count: 2, rated_power_kw: 5400, duty_class: VI, no_load_loss_kw: 12, load_loss_kw: 50,
             rectifier_loss_kw: 10}
    breakers:
      - {setting_a: 4500}
    conductor_types:
      CL540: {continuous_a: 2400, short_time_a: 3600, short_time_s: 300}
    conductors:
      - {type: CL540}
