# ETR 1000 (Frecciarossa 1000) high-speed train (thesis test case 4.1.2, Table 4.2).
name: ETR 1000
description: >-
  Eight-car high-speed EMU with distributed traction (Bo'Bo'+2'2'+Bo'Bo'+2'2'+2'2'+Bo'Bo'+2'2'+Bo'Bo'),
  multi-system (25 kV 50 Hz, 15 kV 16.7 Hz, 3 kV DC, 1.5 kV DC), 360 km/h commercial.
notes:
  - "Source: thesis Table 4.2 (500 t, 202 m, rotating inertia 4 %, motorised weight fraction 0.5, 9.8 MW, 370 kN at standstill, 0.7 m/s2 acceleration / 1.2 m/s2 deceleration, 400 km/h design / 360 km/h commercial, pad consumption 0.1-0.2 cm3/MJ)."
  - "POWER BY SUPPLY SYSTEM (Wikipedia de 'FS ETR 1000'): 9.8 MW at 25 kV 50 Hz, 6.9 MW at 15 kV 16.7 Hz and at 3 kV DC, 3.05 MW at 1.5 kV DC. The thesis uses 9.8 MW on the 3 kV Direttissima: scenarios that follow the thesis set traction_power_kw: 9800 on their vehicle reference and say so; without an override a 3 kV DC run uses the manufacturer's 6.9 MW."
  - "Maximum speed: 360 km/h commercial (vehicle max_speed_kmh). At 3 kV DC the train is limited to 300 km/h (Wikipedia de); the effort curve's max_speed_kmh cannot depend on the supply system, so this limit is NOT enforced by the file. The bundled 3 kV lines are limited to 250 km/h, so it does not bind there."
  - "Traction: parametric, 370 kN constant (isotorque) up to the power hyperbola, then constant power P/v (base speed 95 km/h at 9.8 MW, 67 km/h at 6.9 MW). No 1/v^2 region is given (ESTIMATE: isopower to top speed)."
  - "Electric brake (ESTIMATE): 200 kN maximum, 8 MW (same for all supply systems: regenerative where the line is receptive, rheostatic otherwise), chosen so that electric + pneumatic give about the 1.2 m/s2 of Table 4.2 over the speed range. The parametric form has no low-speed fade; the real brake fades near standstill (asynchronous drive, a few km/h)."
  - "Blending electric_first (the brake control of a distributed-traction EMU): the electric brake takes the braking effort first, up to its curve (200 kN to 144 km/h, then 8 MW / v: 115 kN at 250 km/h), adhesion-limited on the motored axles; the pneumatic brake adds the rest. At the 0.9 m/s2 service deceleration (423 kN at 250 km/h) the electric brake covers 27 % of the force at 250 km/h, 44 % below 144 km/h, 37 % of the braking work of a stop from 250 km/h on level track. The deceleration it sustains alone, the eco braking style's, is 0.30 m/s2 (railnet.physics.braking; docs/validation.md, section 8)."
  - "Pneumatic brake (ESTIMATE): 0.9 m/s2 of the whole train from the electro-pneumatic disc brakes. The magnetic track brake (emergency only) is not modelled. Pad wear 0.15 cm3/MJ, the middle of Table 4.2's 0.1-0.2."
  - "Running resistance (ESTIMATE): Davis coefficients mass-scaled from the OSRD generic high-speed train (A, B with mass, C unchanged), about 45 kN at 250 km/h; no published ETR 1000 figures were found."
  - "max_acceleration_mps2 0.7 from Table 4.2. service_deceleration_mps2 0.9 (ESTIMATE: normal service braking; Table 4.2's 1.2 m/s2 is the braking performance, used by full braking)."
  - "Auxiliary power 500 kW (ESTIMATE: HVAC, lighting, converters and compressors of eight cars, 470 seats). Efficiencies: model defaults (ESTIMATE)."
mass_t: 500
length_m: 202
rotating_mass_percent: 4
max_speed_kmh: 360
motored_mass_fraction: 0.5
resistance:
  form: davis
  a_n: 3800
  b_n_per_mps: 137
  c_n_per_mps2: 6.56
  estimated: true
  source: "mass-scaled from OSRD tests/data/rolling_stocks/realistic/high-speed-train.json (reference/rollingstock.md); estimate"
traction:
  max_force_kn: 370
  power_kw: {"25kV_50Hz": 9800, "15kV_16.7Hz": 6900, "3kV_DC": 6900, "1.5kV_DC": 3050}
electric_brake:
  regenerative: true
  rheostat: true
  effort:
    max_force_kn: 200
    power_kw: 8000
pneumatic_brake:
  max_deceleration_mps2: 0.9
  pad_wear_cm3_per_mj: 0.15
blending:
  strategy: electric_first
auxiliary_power_kw: 500
max_acceleration_mps2: 0.7
service_deceleration_mps2: 0.9
supply_systems: ["25kV_50Hz", "15kV_16.7Hz", "3kV_DC", "1.5kV_DC"]
