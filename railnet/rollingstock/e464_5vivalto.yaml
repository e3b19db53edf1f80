# E464 locomotive + 5 Vivalto double-deck coaches (thesis test case 4.1.1, Table 4.1).
name: E464 + 5 Vivalto
description: >-
  Regional push-pull consist: one FS E464 Bo'Bo' locomotive (traction and electric braking) and five
  Vivalto double-deck coaches (pneumatic braking only). 3 kV DC, 160 km/h.
notes:
  - "Source: thesis Table 4.1 (mass 350 t, length 150 m, 3.5 MW hourly / 3.0 MW continuous at the wheels, 200 kN at standstill, 180 kN at 60 km/h, electric braking 3 MW up to 127 km/h with 85 kN at 127 km/h, 160 km/h, braked mass 125 %, 3 kV DC and 1.5 kV DC)."
  - "Units: E464 72 t, 15.75 m (Wikipedia it/en 'FS Class E.464'); Vivalto coach 50 t empty, 26.06 m (Wikipedia it 'Vivalto')."
  - "mass_t is the thesis's 350 t; the units sum to 72 + 5 x 50 = 322 t (empty coaches), the ~28 t difference is taken as passenger load. Units are used only for the adhesive (motored) fraction, 72 / 322 = 0.224."
  - "length_m is the thesis's 150 m; the units sum to 15.75 + 5 x 26.06 = 146.05 m (the thesis figure is kept as given)."
  - "Traction: tabulated from Table 4.1. It uses the 3.0 MW CONTINUOUS power at the wheels (not the 3.5 MW hourly rating): 200 kN at 0 km/h falling linearly to 180 kN at 60 km/h (180 kN x 16.67 m/s = 3.0 MW), then F = 3.0 MW / v up to 160 km/h (67.5 kN at 160 km/h, matching Table 4.1's 'max traction effort at max speed 67.5'; 135 kN at 80 km/h, matching Wikipedia's 135 kN continuous at 80 km/h)."
  - "Traction at 1.5 kV DC is half power on the real locomotive (Wikipedia it); a tabulated curve cannot depend on the supply system, so runs at 1.5 kV DC with this file overstate the power above ~30 km/h."
  - "Electric brake: 3 MW (Table 4.1) as F = 3 MW / v between 72 and 127 km/h (85.04 kN at 127 km/h, Table 4.1's 85 kN). ESTIMATES: the maximum electric braking force of 150 kN below 72 km/h; above 127 km/h the power is taken to fall as 1/v (force as 1/v^2, thesis Fig 3.3 third region: 53.6 kN at 160 km/h); the low-speed fade, full force down to 15 km/h, linearly to 0 at 5 km/h and 0 below, so the pneumatic brake takes over at low speed (thesis Fig 4.2)."
  - "Blending electric_first: the locomotive's electric brake first, up to its curve (adhesion-limited on its 72 t), the pneumatic brakes of the whole consist for the rest and below the 5-15 km/h fade. The electric brake alone sustains 0.25 m/s2 of the whole consist (53.6 kN + 37.7 kN of resistance at 160 km/h over 373 t: the eco braking style's deceleration, railnet.physics.braking). The thesis's E464 figures need its braking request to scale the electric brake curve (blending electric_request on the thesis scenarios' vehicle reference; docs/studies.md)."
  - "Pneumatic brake (ESTIMATE): braked mass 125 % (Table 4.1) taken as a maximum friction deceleration of 1.1 m/s2 of the whole consist (all axles, coaches and locomotive). Pad wear 0.15 cm3/MJ is the mid value of Table 4.2's 0.1-0.2 range (given there for the ETR 1000)."
  - "Running resistance (ESTIMATE): Davis coefficients scaled by mass from a loco + double-deck coaches set (SUMO REDosto7 fit), about 38 kN at 160 km/h; no published figures for E464 + Vivalto were found."
  - "Rotating mass 6.5 % (ESTIMATE): locomotive ~15 % of its 72 t, coaches ~4 % of 250 t, about 21 t over 322 t."
  - "Auxiliary power 250 kW (ESTIMATE): locomotive auxiliaries plus HVAC and lighting of five double-deck coaches."
  - "service_deceleration_mps2 0.65 (ESTIMATE, typical regional service braking). Efficiencies: defaults of the model (ESTIMATE)."
mass_t: 350
length_m: 150
rotating_mass_percent: 6.5
max_speed_kmh: 160
units:
  - {name: E464, count: 1, mass_t: 72, length_m: 15.75, electric_brake: true, notes: "Bo'Bo', 4 asynchronous motors, traction and electric braking"}
  - {name: Vivalto coach, count: 5, mass_t: 50, length_m: 26.06, electric_brake: false, notes: "double-deck coach, pneumatic braking only; mass empty"}
resistance:
  form: davis
  a_n: 6900
  b_n_per_mps: 103
  c_n_per_mps2: 13.3
  estimated: true
  source: "mass-scaled from the SUMO REDosto7 loco + double-deck coaches fit (reference/rollingstock.md); estimate"
traction:
  # [km/h, kN] at the wheels: 200 -> 180 kN linear to 60 km/h, then 3.0 MW continuous / v
  table_kmh_kn: [[0, 200], [60, 180], [65, 166.15], [70, 154.29], [75, 144.0], [80, 135.0], [85, 127.06],
                 [90, 120.0], [95, 113.68], [100, 108.0], [105, 102.86], [110, 98.18], [115, 93.91], [120, 90.0],
                 [125, 86.4], [130, 83.08], [135, 80.0], [140, 77.14], [145, 74.48], [150, 72.0], [155, 69.68],
                 [160, 67.5]]
electric_brake:
  regenerative: true
  rheostat: true
  effort:
    # [km/h, kN]: 0 below 5 km/h, fade 5-15 km/h (estimate), 150 kN (estimate) to 72 km/h,
    # 3 MW / v to 127 km/h (Table 4.1), 85.04 kN x (127/v)^2 above (estimate)
    table_kmh_kn: [[0, 0], [5, 0], [15, 150], [72, 150], [75, 144.0], [80, 135.0], [85, 127.06], [90, 120.0],
                   [95, 113.68], [100, 108.0], [105, 102.86], [110, 98.18], [115, 93.91], [120, 90.0],
                   [125, 86.4], [127, 85.04], [130, 81.16], [135, 75.26], [140, 69.98], [145, 65.24],
                   [150, 60.96], [155, 57.09], [160, 53.58]]
braked_mass_percent: 125  # Table 4.1 (ETCS conversion model / RFI A1-A2 braking curves)
pneumatic_brake:
  max_deceleration_mps2: 1.1
  pad_wear_cm3_per_mj: 0.15
blending:
  strategy: electric_first
auxiliary_power_kw: 250
service_deceleration_mps2: 0.65
supply_systems: ["3kV_DC", "1.5kV_DC"]
