# Mutation-suite input (tests/hardening/mutation.py): station traffic in the timetable's form with periodic
# patterns (a turn-back pattern formed_by another), a service starting out on the line, and interlocking
# settings, so that those fields are mutated like the bundled files.
name: station_patterns
topology: firenze_station.yaml
station: Firenze
dt_s: 0.5
until_s: 28800
vehicles: {e464: e464_5vivalto.yaml}
interlocking: {policy: timetable, approach_m: 1500, departure_lead_s: 30, terminal_hold_s: 300, route_setting_s: 5}
timetable:
  services:
    - id: L1
      vehicle: e464
      enter_from_km: 6.0
      itinerary: {signals: [EE, X6W]}
      stops: [{stop: East2, departure: "07:05"}, {stop: Firenze, platform: "6", arrival: "07:12"}]
  patterns:
    - id: R
      vehicle: e464
      itinerary: {signals: [EE, X3W]}
      every: 20 min
      from: "07:00"
      until: "07:40"
      stops: [{stop: East2, departure: 30}, {stop: Firenze, platform: "3", arrival: "0:04"}]
    - id: RR
      vehicle: e464
      itinerary: {signals: [X3E, BE]}
      every: 20 min
      from: "07:00"
      until: "07:40"
      formed_by: R
      exit_to_km: 4.0
      stops: [{stop: Firenze, platform: "3", departure: "0:12", min_dwell_s: 60}, {stop: East1}]
