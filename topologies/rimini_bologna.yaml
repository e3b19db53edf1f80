# Bologna Centrale - Rimini (km from Bologna Centrale; part of the Bologna - Ancona line), 3 kV DC, double track.
name: Bologna - Rimini
description: >-
  Bologna Centrale (km 0) to Rimini (km 111.042) on the Bologna - Ancona line, double track, 3 kV DC.
  Stations and km points from reference/lines.md; profile and curves synthetic. The thesis (4.1.1) studies
  the Forli Villanova - Rimini section (about 50 km).
notes:
  - "Stations and km points: Wikipedia 'Bologna-Ancona railway' route map, as in reference/lines.md."
  - "Forli Villanova at km 62.0 is an ESTIMATE (lines.md: km 61-63, not published). It is the RFI substation at Villanova di Forli (first 3 kV DC substation with braking-energy storage in Italy, in service Oct 2022), the start of the thesis's section; it is listed as a timing point, not a passenger station."
  - "Tracks: '1' runs towards increasing km (Bologna -> Rimini), '2' towards decreasing km (Rimini -> Bologna)."
  - "Stopping points (ESTIMATES): the head stops 0.12-0.15 km beyond the station km in the running direction; at the ends of the modelled line, departing trains start with the whole train on the line (Bologna Centrale track 1: km 0.20, Rimini track 2: km 110.85) and arriving trains stop at the line end (Bologna Centrale track 2: km 0.0, Rimini track 1: km 111.042)."
  - "SPEED LIMITS (ESTIMATES after lines.md): 180 km/h over most of the line, 160 km/h through Forli, 140 km/h Forlimpopoli - Santarcangelo (before the upgrades; 200 km/h planned), 160 km/h Santarcangelo - Rimini Fiera; station throats: 60 km/h at Bologna Centrale and Rimini, 100/150 km/h on the Bologna approach (San Vitale), 100 km/h on the Rimini approach."
  - "GRADIENTS ARE SYNTHETIC (Po plain, within +-3 per mille): about 54 m at Bologna, 40-65 m from San Lazzaro to Cesena, about 12 m at Rimini. Replace the 'gradients' list ([from_km, per mille]) with surveyed data when available."
  - "CURVES ARE SYNTHETIC: the line is nearly straight along the Via Emilia; radii >= 2000 m at 180 km/h, 1100-1500 m in the 140/160 km/h sections, 400-600 m in the station throats. Replace the 'curves' list with surveyed data when available."
  - "ELECTRICAL (thesis Table 4.1, given for Forli Villanova - Rimini and applied to the whole line): 3 kV DC, substations 3660 V no-load behind 0.1 ohm, contact line (loop) 0.04 ohm/km on both tracks; non-reversible (rectifier diodes), each feeding tracks 1 and 2 through one busbar."
  - "SUBSTATION RATING IS ASSUMED: Table 4.1's 5.4 MW is the MEAN substation power, not a rating; max_power_w 10.8 MW (twice the mean, as if two 5.4 MW rectifier groups) is an assumption. No current limit is set."
  - "SUBSTATION POSITIONS ARE ESTIMATES (not published): 8 substations; 'Forli Villanova' is the real RFI site (km 62.0 is itself an estimate, see above); SSE01-SSE04 (km 1.0-46.8) and SSE06-SSE08 (km 78.2-110.5) are placed about 15-16 km apart; ends fed one-sided. Replace with the real RFI sites when available."
  - "PARALLELING POSTS (ESTIMATES): one midway in every span, bonding tracks 1 and 2 through 0.001 ohm (assumed)."
  - "RATINGS ARE ESTIMATES (RFI does not publish them per site): every substation two transformer + 12-pulse rectifier groups of 5400 kW (a usual RFI 3 kV DC group size), duty class VI (heavy traction: 150 % for 2 h, 300 % for 1 min after rated load, docs/supply.md); losses per group 12 kW no-load, 50 kW transformer load loss and 10 kW rectifier conduction loss at rated load (about 1.3 % in all, typical of the size); feeder breakers set at 4500 A on every track (above the largest current an ETR 1000 draws in the bundled peak, 4.1 kA); contact line CL440 (2 x 100 mm2 contact wires + 2 x 120 mm2 catenary wires, copper) rated 2000 A continuous and 3000 A for 5 min (copper at 80 degC in still air, estimated)."
length_km: 111.042
tracks:
  - {id: "1", direction: increasing}
  - {id: "2", direction: decreasing}
speed_limits: [[0.0, 60], [1.8, 100], [4.0, 150], [6.5, 180], [63.5, 160], [66.0, 180], [71.506, 140],
               [101.273, 160], [109.0, 100], [110.3, 60]]
# SYNTHETIC [from_km, per mille], + uphill towards increasing km
gradients: [[0.0, -0.4], [2.6, 1.2], [8.0, 0.6], [13.0, -0.8], [17.0, 0.9], [23.0, -1.5], [30.0, -0.8],
            [34.0, -0.3], [42.0, -1.2], [49.0, -0.6], [56.0, 0.4], [62.0, -0.5], [66.0, 1.5], [72.0, 2.0],
            [78.0, -0.8], [83.0, 0.8], [86.0, -2.5], [92.0, -1.2], [97.0, -2.0], [101.5, -1.0],
            [106.0, -2.5], [109.5, 0.0]]
# SYNTHETIC curves
curves:
  - {from_km: 0.3, to_km: 1.2, radius_m: 400}
  - {from_km: 2.0, to_km: 2.6, radius_m: 600}
  - {from_km: 4.2, to_km: 5.0, radius_m: 1200}
  - {from_km: 10.5, to_km: 11.6, radius_m: 3500}
  - {from_km: 19.0, to_km: 20.2, radius_m: 4000}
  - {from_km: 29.5, to_km: 30.4, radius_m: 3000}
  - {from_km: 33.6, to_km: 34.4, radius_m: 2500}
  - {from_km: 45.0, to_km: 46.0, radius_m: 4000}
  - {from_km: 48.6, to_km: 49.6, radius_m: 2000}
  - {from_km: 57.0, to_km: 58.1, radius_m: 4000}
  - {from_km: 64.2, to_km: 65.3, radius_m: 1500}
  - {from_km: 76.0, to_km: 77.2, radius_m: 1200}
  - {from_km: 82.2, to_km: 83.0, radius_m: 1100}
  - {from_km: 93.0, to_km: 94.0, radius_m: 1500}
  - {from_km: 100.8, to_km: 101.7, radius_m: 1200}
  - {from_km: 106.5, to_km: 107.4, radius_m: 1200}
  - {from_km: 110.3, to_km: 110.9, radius_m: 500}
stations:
  - {name: Bologna Centrale, km: 0.000, stops: {"1": 0.200, "2": 0.000}}
  - {name: Bologna San Vitale, km: 2.628, stops: {"1": 2.758, "2": 2.498}}
  - {name: San Lazzaro di Savena, km: 6.545, stops: {"1": 6.675, "2": 6.415}}
  - {name: Ozzano dell'Emilia, km: 13.013, stops: {"1": 13.143, "2": 12.883}}
  - {name: Varignana, km: 16.256, stops: {"1": 16.386, "2": 16.126}}
  - {name: Castel San Pietro Terme, km: 23.034, stops: {"1": 23.164, "2": 22.904}}
  - {name: Imola, km: 34.056, stops: {"1": 34.206, "2": 33.906}}
  - {name: Castel Bolognese-Riolo Terme, km: 41.832, stops: {"1": 41.962, "2": 41.702}}
  - {name: Faenza, km: 49.062, stops: {"1": 49.212, "2": 48.912}}
  - {name: Forli Villanova, km: 62.0}
  - {name: Forli, km: 64.773, stops: {"1": 64.923, "2": 64.623}}
  - {name: Villa Selva, km: 69.510, stops: {"1": 69.640, "2": 69.380}}
  - {name: Forlimpopoli-Bertinoro, km: 71.506, stops: {"1": 71.636, "2": 71.376}}
  - {name: Cesena, km: 82.624, stops: {"1": 82.774, "2": 82.474}}
  - {name: Gambettola, km: 89.632, stops: {"1": 89.762, "2": 89.502}}
  - {name: Savignano sul Rubicone, km: 96.216, stops: {"1": 96.346, "2": 96.086}}
  - {name: Santarcangelo di Romagna, km: 101.273, stops: {"1": 101.403, "2": 101.143}}
  - {name: Santa Giustina di Romagna, km: 103.253, stops: {"1": 103.383, "2": 103.123}}
  - {name: Rimini Fiera, km: 106.969, stops: {"1": 107.099, "2": 106.839}}
  - {name: Rimini, km: 111.042, stops: {"1": 111.042, "2": 110.850}}
# Electrical installations: see notes (ELECTRICAL, SUBSTATION RATING IS ASSUMED, SUBSTATION POSITIONS ARE ESTIMATES).
electrical:
  contact_line_ohm_per_km: 0.04
  substations:
    - {id: SSE01, km: 1.0, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
    - {id: SSE02, km: 16.2, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
    - {id: SSE03, km: 31.5, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
    - {id: SSE04, km: 46.8, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
    - {id: Forli Villanova, km: 62.0, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
    - {id: SSE06, km: 78.2, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
    - {id: SSE07, km: 94.3, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
    - {id: SSE08, km: 110.5, voltage_v: 3660, resistance_ohm: 0.1, reversible: false, max_power_w: 10800000, tracks: ["1", "2"]}
  paralleling_posts:
    - {id: PP01, km: 8.6, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP02, km: 23.85, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP03, km: 39.15, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP04, km: 54.4, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP05, km: 70.1, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP06, km: 86.25, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP07, km: 102.4, resistance_ohm: 0.001, tracks: ["1", "2"]}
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
      CL440: {continuous_a: 2000, short_time_a: 3000, short_time_s: 300}
    conductors:
      - {type: CL440}
# Signalling (thesis 4.5). ESTIMATED LAYOUT, not the real one: the line has conventional signalling with SCMT
# train protection; the thesis's 4.5 studies nonetheless supervise the E464 with the ETCS braking curves, so the
# layout is modelled as ETCS Level 2 with fixed blocks. Block length 1350 m (ESTIMATE: a usual Italian automatic
# block section on a 180 km/h line) from Bologna Centrale to Rimini; conventional signalling in the two station
# throats (km 0-2 and km 109-111.042).
signalling:
  tracks:
    - track: "1"
      direction: increasing
      sections:
        - {from_km: 0.0, to_km: 2.0, system: conventional}
        - {from_km: 2.0, to_km: 109.0, system: etcs_l2}
        - {from_km: 109.0, to_km: 111.042, system: conventional}
      block_spacing: {from_km: 0.5, to_km: 110.5, length_m: 1350.0}
    - track: "2"
      direction: decreasing
      sections:
        - {from_km: 0.0, to_km: 2.0, system: conventional}
        - {from_km: 2.0, to_km: 109.0, system: etcs_l2}
        - {from_km: 109.0, to_km: 111.042, system: conventional}
      block_spacing: {from_km: 0.5, to_km: 110.5, length_m: 1350.0}
