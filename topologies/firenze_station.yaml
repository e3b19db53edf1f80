# Firenze station area (track graph) joined to the Firenze - Roma "Direttissima" (km from Firenze Santa Maria Novella), 3 kV DC, double track.
name: Direttissima with the Firenze station area
description: >-
  Firenze SMN (km 0) to Roma Termini (km 261.03) over the Direttissima high-speed line (Rovezzano - Settebagni),
  double track. Stations and junction km points from reference/lines.md; profile and curves synthetic.
notes:
  - "Stations and km points: Wikipedia 'Florence-Rome high-speed railway' route map (after the Atlante delle ferrovie italiane), as in reference/lines.md. Junctions (Valdarno, Arezzo, Chiusi, Orvieto, Orte Nord/Sud) are listed as stations because they are timing points; no train stops there."
  - "Tracks: '1' runs towards increasing km (Firenze -> Roma), '2' towards decreasing km (Roma -> Firenze)."
  - "Stopping points (ESTIMATES): at through stations the head stops 0.15-0.17 km beyond the station km in the running direction; at the termini the head stands at the buffer end (Firenze SMN track 2: km 0.05, Roma Termini track 1: km 261.0) and departing trains start with the whole train on the line (Firenze SMN track 1: km 0.40, Roma Termini track 2: km 260.60)."
  - "SPEED LIMITS (ESTIMATES): 250 km/h over the high-speed section from Rovezzano (km 6.95) to km 242; approaches: 60 km/h station throat at Firenze SMN, 100 km/h to Campo di Marte, 160 km/h to Rovezzano; at the Roma end 200 km/h from km 242, 160 km/h in the Roma urban section from Settebagni to Roma Tiburtina, 100 km/h beyond, 60 km/h in the Termini throat."
  - "GRADIENTS ARE SYNTHETIC (the surveyed profile is not public here): plausible values within +-8 per mille (the line's maximum), giving about 50 m at Firenze, 135 m in the Valdarno, 230-250 m from Arezzo to Chiusi, 120 m near Orvieto, 60 m at Orte and 30-50 m in Roma. km 27.5-47.5 is level AND straight (synthetic) and limited to 250 km/h for the thesis 4.2 validation manoeuvre. Replace the 'gradients' list ([from_km, per mille]) with surveyed data when available."
  - "CURVES ARE SYNTHETIC: radii >= 3000 m on the high-speed section (its design minimum), 250-1500 m in the approaches, consistent with the speed limits (cant 160 mm + 100 mm deficiency). Replace the 'curves' list with surveyed data when available."
  - "ELECTRICAL (thesis Table 4.2): 3 kV DC, substations 3700 V no-load behind 0.09 ohm, contact line (loop) 0.05 ohm/km on both tracks; non-reversible (rectifier diodes), each feeding tracks 1 and 2 through one busbar; no power or current rating is published, so none is set (unlimited)."
  - "SUBSTATION POSITIONS ARE ESTIMATES (not published): 18 substations SSE01-SSE18 from km 4.5 to km 254.4, 17 spans with the thesis's spacing (mean 14.7 km, min 12.0 km, max 16.8 km); ends fed one-sided (km 0-4.5 from SSE01, km 254.4-261.03 from SSE18). km 29.0-44.2 is one span holding the km 30 validation manoeuvre. Replace with the real RFI sites when available."
  - "PARALLELING POSTS (ESTIMATES): one midway in every span, bonding tracks 1 and 2 through 0.001 ohm (assumed)."
  - "STATION AREA (SYNTHETIC, not the real Firenze SMN layout, which is a terminus): a through station like thesis Fig 5.1 with six 450 m platform tracks (platforms 25-425 m), two throats each with two approach tracks and two crossovers, 30 km/h ladder turnouts and 60 km/h crossovers; written by railnet.stations.layouts.through_station(). The east approaches join the Direttissima tracks 1 and 2 at km 0; the west approaches end at the edge of the model (towards a second line, not modelled). Electrical sections: W and E (throats), PA (platforms 1-3), PB (platforms 4-6), separated by section insulators; the station substation SSE_FI feeds each platform track and each throat (3700 V behind 0.09 ohm as the line's; feeder resistances ESTIMATES), the east throat also through the Direttissima's contact lines at km 0."
  - "RATINGS ARE ESTIMATES (RFI does not publish them per site): every substation two transformer + 12-pulse rectifier groups of 5400 kW (a usual RFI 3 kV DC group size), duty class VI (heavy traction: 150 % for 2 h, 300 % for 1 min after rated load, docs/supply.md); losses per group 12 kW no-load, 50 kW transformer load loss and 10 kW rectifier conduction loss at rated load (about 1.3 % in all, typical of the size); feeder breakers set at 4500 A on every track (above the largest current an ETR 1000 draws in the bundled peak, 4.1 kA); contact line CL540 (2 x 150 mm2 contact wires + 2 x 120 mm2 catenary wires, copper) rated 2400 A continuous and 3600 A for 5 min (copper at 80 degC in still air, estimated)."
length_km: 261.03
tracks:
  - {id: "1", direction: increasing}
  - {id: "2", direction: decreasing}
speed_limits: [[0.0, 60], [1.2, 100], [4.5, 160], [6.95, 250], [242.0, 200], [244.81, 160], [257.0, 100],
               [259.8, 60]]
# SYNTHETIC [from_km, per mille], + uphill towards increasing km
gradients: [[0.0, 0.0], [1.2, 2.5], [4.5, 4.0], [10.0, 6.0], [16.0, -2.0], [20.0, 3.5], [27.5, 0.0],
            [47.5, 7.5], [54.0, 8.0], [58.0, 3.0], [64.0, -1.5], [70.0, 1.0], [84.0, -0.5], [95.0, 1.5],
            [104.0, -0.8], [118.0, 1.2], [125.0, -6.5], [133.0, -7.8], [139.0, -3.0], [146.0, 2.0],
            [150.0, -1.0], [157.0, 4.0], [163.0, -5.5], [172.0, -3.0], [180.0, -2.0], [187.0, 0.5],
            [196.0, -1.5], [206.0, 3.0], [212.0, -2.5], [222.0, 1.0], [232.0, -2.0], [244.81, 0.5],
            [250.0, 3.0], [254.0, -1.0], [257.0, 2.5], [260.5, 0.0]]
# SYNTHETIC curves
curves:
  - {from_km: 0.3, to_km: 0.9, radius_m: 300}
  - {from_km: 1.4, to_km: 2.2, radius_m: 600}
  - {from_km: 3.0, to_km: 3.6, radius_m: 650}
  - {from_km: 5.0, to_km: 5.8, radius_m: 1300}
  - {from_km: 6.2, to_km: 6.9, radius_m: 1500}
  - {from_km: 9.0, to_km: 11.5, radius_m: 3500}
  - {from_km: 14.0, to_km: 16.2, radius_m: 4000}
  - {from_km: 19.5, to_km: 22.0, radius_m: 3200}
  - {from_km: 24.0, to_km: 26.0, radius_m: 5000}
  - {from_km: 49.0, to_km: 51.5, radius_m: 4000}
  - {from_km: 55.0, to_km: 58.0, radius_m: 3000}
  - {from_km: 63.5, to_km: 66.0, radius_m: 5000}
  - {from_km: 69.0, to_km: 70.5, radius_m: 4500}
  - {from_km: 78.0, to_km: 81.0, radius_m: 6000}
  - {from_km: 88.0, to_km: 90.5, radius_m: 3500}
  - {from_km: 97.0, to_km: 99.5, radius_m: 4000}
  - {from_km: 110.0, to_km: 113.0, radius_m: 3000}
  - {from_km: 118.0, to_km: 121.0, radius_m: 5000}
  - {from_km: 131.0, to_km: 133.5, radius_m: 3200}
  - {from_km: 139.0, to_km: 141.5, radius_m: 4000}
  - {from_km: 149.0, to_km: 151.0, radius_m: 3000}
  - {from_km: 160.0, to_km: 162.5, radius_m: 3500}
  - {from_km: 168.0, to_km: 171.0, radius_m: 5000}
  - {from_km: 177.0, to_km: 179.5, radius_m: 3000}
  - {from_km: 190.0, to_km: 192.0, radius_m: 4000}
  - {from_km: 201.0, to_km: 204.0, radius_m: 3500}
  - {from_km: 211.0, to_km: 213.5, radius_m: 6000}
  - {from_km: 220.0, to_km: 222.5, radius_m: 3000}
  - {from_km: 229.0, to_km: 231.5, radius_m: 4500}
  - {from_km: 237.0, to_km: 239.0, radius_m: 3200}
  - {from_km: 242.5, to_km: 243.5, radius_m: 2500}
  - {from_km: 246.0, to_km: 247.0, radius_m: 1500}
  - {from_km: 249.0, to_km: 249.8, radius_m: 1200}
  - {from_km: 252.0, to_km: 252.8, radius_m: 1300}
  - {from_km: 255.0, to_km: 255.8, radius_m: 1200}
  - {from_km: 257.5, to_km: 258.3, radius_m: 600}
  - {from_km: 259.0, to_km: 259.6, radius_m: 500}
  - {from_km: 260.2, to_km: 260.7, radius_m: 250}
stations:
  - {name: Firenze SMN, km: 0.00, stops: {"1": 0.40, "2": 0.05}}
  - {name: Firenze Campo di Marte, km: 3.96, stops: {"1": 4.11, "2": 3.81}}
  - {name: Firenze Rovezzano, km: 6.95, stops: {"1": 7.10, "2": 6.80}}
  - {name: Valdarno Nord, km: 26.25}
  - {name: Valdarno Sud, km: 46.28}
  - {name: Arezzo Nord, km: 61.44}
  - {name: Arezzo Sud, km: 71.96}
  - {name: Chiusi Nord, km: 106.78}
  - {name: Chiusi Sud, km: 126.64}
  - {name: Orvieto Nord, km: 146.11}
  - {name: Orvieto Sud, km: 156.61}
  - {name: Orte Nord, km: 186.82}
  - {name: Orte Sud, km: 196.35}
  - {name: Settebagni, km: 244.81, stops: {"1": 244.96, "2": 244.66}}
  - {name: Fidene, km: 248.26, stops: {"1": 248.41, "2": 248.11}}
  - {name: Nuovo Salario, km: 250.70, stops: {"1": 250.85, "2": 250.55}}
  - {name: Roma Nomentana, km: 253.85, stops: {"1": 254.00, "2": 253.70}}
  - {name: Roma Tiburtina, km: 256.53, stops: {"1": 256.70, "2": 256.36}}
  - {name: Roma Termini, km: 261.03, stops: {"1": 261.00, "2": 260.60}}
# Electrical installations: see notes (ELECTRICAL, SUBSTATION POSITIONS ARE ESTIMATES, PARALLELING POSTS).
electrical:
  contact_line_ohm_per_km: 0.05
  substations:
    - {id: SSE01, km: 4.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE02, km: 16.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE03, km: 29.0, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE04, km: 44.2, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE05, km: 59.0, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE06, km: 73.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE07, km: 88.6, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE08, km: 103.4, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE09, km: 118.6, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE10, km: 133.3, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE11, km: 148.0, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE12, km: 164.8, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE13, km: 179.4, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE14, km: 194.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE15, km: 209.6, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE16, km: 224.5, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE17, km: 239.6, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
    - {id: SSE18, km: 254.4, voltage_v: 3700, resistance_ohm: 0.09, reversible: false, tracks: ["1", "2"]}
  paralleling_posts:
    - {id: PP01, km: 10.5, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP02, km: 22.75, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP03, km: 36.6, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP04, km: 51.6, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP05, km: 66.25, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP06, km: 81.05, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP07, km: 96, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP08, km: 111, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP09, km: 125.95, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP10, km: 140.65, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP11, km: 156.4, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP12, km: 172.1, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP13, km: 186.95, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP14, km: 202.05, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP15, km: 217.05, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP16, km: 232.05, resistance_ohm: 0.001, tracks: ["1", "2"]}
    - {id: PP17, km: 247, resistance_ohm: 0.001, tracks: ["1", "2"]}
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
# Signalling (thesis 2; lines.md: ETCS Level 2 from Rovezzano to Orvieto Sud, conventional signalling elsewhere).
# Block lengths are ESTIMATES (not published): 2700 m blocks, 3-aspect signals on the conventional ends,
# ETCS L2 blocks (RBC movement authorities to block ends) in between.
signalling:
  tracks:
    - track: "1"
      direction: increasing
      sections:
        - {from_km: 0.0, to_km: 6.95, system: conventional}
        - {from_km: 6.95, to_km: 156.61, system: etcs_l2}
        - {from_km: 156.61, to_km: 261.03, system: conventional}
      block_spacing: {from_km: 0.5, to_km: 260.5, length_m: 2700.0}
    - track: "2"
      direction: decreasing
      sections:
        - {from_km: 0.0, to_km: 6.95, system: conventional}
        - {from_km: 6.95, to_km: 156.61, system: etcs_l2}
        - {from_km: 156.61, to_km: 261.03, system: conventional}
      block_spacing: {from_km: 0.5, to_km: 260.5, length_m: 2700.0}

# station area generated by railnet.stations.layouts.through_station()
track_graph:
  sections:
  - {id: P1, length_m: 450.0, speed_limit_kmh: 60.0, electrical_section: PA, gradient_permille: 0.0}
  - {id: P2, length_m: 450.0, speed_limit_kmh: 60.0, electrical_section: PA, gradient_permille: 0.0}
  - {id: P3, length_m: 450.0, speed_limit_kmh: 60.0, electrical_section: PA, gradient_permille: 0.0}
  - {id: P4, length_m: 450.0, speed_limit_kmh: 60.0, electrical_section: PB, gradient_permille: 0.0}
  - {id: P5, length_m: 450.0, speed_limit_kmh: 60.0, electrical_section: PB, gradient_permille: 0.0}
  - {id: P6, length_m: 450.0, speed_limit_kmh: 60.0, electrical_section: PB, gradient_permille: 0.0}
  - {id: DW1, length_m: 1500.0, speed_limit_kmh: 100.0, electrical_section: W, gradient_permille: -1.5}
  - {id: TW1, length_m: 150.0, speed_limit_kmh: 80.0, electrical_section: W, gradient_permille: 0.0}
  - {id: KW1, length_m: 60.0, speed_limit_kmh: 60.0, electrical_section: W, gradient_permille: 0.0}
  - {id: DW2, length_m: 1500.0, speed_limit_kmh: 100.0, electrical_section: W, gradient_permille: -1.5}
  - {id: TW2, length_m: 150.0, speed_limit_kmh: 80.0, electrical_section: W, gradient_permille: 0.0}
  - {id: KW2, length_m: 60.0, speed_limit_kmh: 60.0, electrical_section: W, gradient_permille: 0.0}
  - {id: CWa, length_m: 85.0, speed_limit_kmh: 60.0, electrical_section: W, gradient_permille: 0.0}
  - {id: CWb, length_m: 85.0, speed_limit_kmh: 60.0, electrical_section: W, gradient_permille: 0.0}
  - {id: DE1, length_m: 1500.0, speed_limit_kmh: 100.0, electrical_section: E, gradient_permille: 2.0}
  - {id: TE1, length_m: 150.0, speed_limit_kmh: 80.0, electrical_section: E, gradient_permille: 0.0}
  - {id: KE1, length_m: 60.0, speed_limit_kmh: 60.0, electrical_section: E, gradient_permille: 0.0}
  - {id: DE2, length_m: 1500.0, speed_limit_kmh: 100.0, electrical_section: E, gradient_permille: 2.0}
  - {id: TE2, length_m: 150.0, speed_limit_kmh: 80.0, electrical_section: E, gradient_permille: 0.0}
  - {id: KE2, length_m: 60.0, speed_limit_kmh: 60.0, electrical_section: E, gradient_permille: 0.0}
  - {id: CEa, length_m: 85.0, speed_limit_kmh: 60.0, electrical_section: E, gradient_permille: 0.0}
  - {id: CEb, length_m: 85.0, speed_limit_kmh: 60.0, electrical_section: E, gradient_permille: 0.0}
  - {id: ME1, length_m: 200.0, speed_limit_kmh: 80.0, electrical_section: E, gradient_permille: 0.0}
  - {id: ME2, length_m: 40.0, speed_limit_kmh: 80.0, electrical_section: E, gradient_permille: 0.0}
  - {id: MW1, length_m: 40.0, speed_limit_kmh: 80.0, electrical_section: W, gradient_permille: 0.0}
  - {id: MW2, length_m: 200.0, speed_limit_kmh: 80.0, electrical_section: W, gradient_permille: 0.0}
  switches:
  - {id: XE1a, stem: 'DE1:start', straight: 'ME1:end', diverging: 'CEb:end', diverging_speed_kmh: 60}
  - {id: XE1b, stem: 'TE1:end', straight: 'ME1:start', diverging: 'CEa:start', diverging_speed_kmh: 60}
  - {id: XE2a, stem: 'ME2:start', straight: 'TE2:end', diverging: 'CEa:end', diverging_speed_kmh: 60}
  - {id: XE2b, stem: 'ME2:end', straight: 'DE2:start', diverging: 'CEb:start', diverging_speed_kmh: 60}
  - {id: XW1a, stem: 'MW1:end', straight: 'TW1:start', diverging: 'CWa:start', diverging_speed_kmh: 60}
  - {id: XW1b, stem: 'MW1:start', straight: 'DW1:end', diverging: 'CWb:end', diverging_speed_kmh: 60}
  - {id: XW2a, stem: 'DW2:end', straight: 'MW2:start', diverging: 'CWb:start', diverging_speed_kmh: 60}
  - {id: XW2b, stem: 'TW2:start', straight: 'MW2:end', diverging: 'CWa:end', diverging_speed_kmh: 60}
  - {id: LE1a, stem: 'TE1:start', straight: 'P1:end', diverging: 'KE1:end', diverging_speed_kmh: 30}
  - {id: LE1b, stem: 'KE1:start', straight: 'P2:end', diverging: 'P3:end', diverging_speed_kmh: 30}
  - {id: LE2a, stem: 'TE2:start', straight: 'P6:end', diverging: 'KE2:end', diverging_speed_kmh: 30}
  - {id: LE2b, stem: 'KE2:start', straight: 'P5:end', diverging: 'P4:end', diverging_speed_kmh: 30}
  - {id: LW1a, stem: 'TW1:end', straight: 'P1:start', diverging: 'KW1:start', diverging_speed_kmh: 30}
  - {id: LW1b, stem: 'KW1:end', straight: 'P2:start', diverging: 'P3:start', diverging_speed_kmh: 30}
  - {id: LW2a, stem: 'TW2:end', straight: 'P6:start', diverging: 'KW2:start', diverging_speed_kmh: 30}
  - {id: LW2b, stem: 'KW2:end', straight: 'P5:start', diverging: 'P4:start', diverging_speed_kmh: 30}
  boundaries:
  - {id: East1, port: 'DE1:end', track: '1', km: 0.0, line_towards: increasing}
  - {id: East2, port: 'DE2:end', track: '2', km: 0.0, line_towards: increasing}
  - {id: West1, port: 'DW1:start'}
  - {id: West2, port: 'DW2:start'}
  signals:
  - {id: X1E, section: P1, offset_m: 440.0, direction: up, kind: exit}
  - {id: X1W, section: P1, offset_m: 10.0, direction: down, kind: exit}
  - {id: X2E, section: P2, offset_m: 440.0, direction: up, kind: exit}
  - {id: X2W, section: P2, offset_m: 10.0, direction: down, kind: exit}
  - {id: X3E, section: P3, offset_m: 440.0, direction: up, kind: exit}
  - {id: X3W, section: P3, offset_m: 10.0, direction: down, kind: exit}
  - {id: X4E, section: P4, offset_m: 440.0, direction: up, kind: exit}
  - {id: X4W, section: P4, offset_m: 10.0, direction: down, kind: exit}
  - {id: X5E, section: P5, offset_m: 440.0, direction: up, kind: exit}
  - {id: X5W, section: P5, offset_m: 10.0, direction: down, kind: exit}
  - {id: X6E, section: P6, offset_m: 440.0, direction: up, kind: exit}
  - {id: X6W, section: P6, offset_m: 10.0, direction: down, kind: exit}
  - {id: EE, section: DE2, offset_m: 150.0, direction: down, kind: main}
  - {id: BE, section: DE1, offset_m: 1400.0, direction: up, kind: block}
  - {id: EW, section: DW1, offset_m: 1350.0, direction: up, kind: main}
  - {id: BW, section: DW2, offset_m: 100.0, direction: down, kind: block}
  platforms:
  - {id: '1', section: P1, from_m: 25.0, to_m: 425.0}
  - {id: '2', section: P2, from_m: 25.0, to_m: 425.0}
  - {id: '3', section: P3, from_m: 25.0, to_m: 425.0}
  - {id: '4', section: P4, from_m: 25.0, to_m: 425.0}
  - {id: '5', section: P5, from_m: 25.0, to_m: 425.0}
  - {id: '6', section: P6, from_m: 25.0, to_m: 425.0}
  electrical:
    contact_line_ohm_per_km: 0.05
    substations:
    - {id: SSE_FI, voltage_v: 3700.0, resistance_ohm: 0.09}
    feeders:
    - {id: F_P1, substation: SSE_FI, section: P1, offset_m: 225.0, resistance_ohm: 0.02}
    - {id: F_P2, substation: SSE_FI, section: P2, offset_m: 225.0, resistance_ohm: 0.02}
    - {id: F_P3, substation: SSE_FI, section: P3, offset_m: 225.0, resistance_ohm: 0.02}
    - {id: F_P4, substation: SSE_FI, section: P4, offset_m: 225.0, resistance_ohm: 0.02}
    - {id: F_P5, substation: SSE_FI, section: P5, offset_m: 225.0, resistance_ohm: 0.02}
    - {id: F_P6, substation: SSE_FI, section: P6, offset_m: 225.0, resistance_ohm: 0.02}
    - {id: F_W, substation: SSE_FI, section: TW1, offset_m: 75.0, resistance_ohm: 0.02}
    - {id: F_E, substation: SSE_FI, section: TE1, offset_m: 75.0, resistance_ohm: 0.02}
