# Station traffic through the Firenze station area (railnet.stations): one morning hour.
name: Firenze station area, one morning hour
description: '32 services through the bundled Firenze station area (topologies/firenze_station.yaml) from 07:00 to 08:00:
  through high-speed trains both ways, regional trains terminating from the Direttissima and from the western line and turning
  back.'
notes: ['SYNTHETIC timetable (not the real Firenze SMN working timetable): through trains every 10 min each way on platforms
    4 (from the Direttissima) and 1 (towards it), regional trains from the Direttissima every 10 min alternately on platforms
    3 and 6 turning back after about 11 min, regional trains from the western line every 15 min alternately on platforms
    2 and 5 turning back after about 12 min.', Trains enter at rest at the outer end of their approach track (1.5 km from
    the throat); the Direttissima itself is not run here.]
topology: firenze_station.yaml
station: Firenze
dt_s: 0.5
until_s: 30600
vehicles: {etr1000: etr1000.yaml, e464: e464_5vivalto.yaml}
interlocking: {policy: fcfs, approach_m: 1500, departure_lead_s: 30, terminal_hold_s: 600}
station_services:
- id: FR9501
  vehicle: etr1000
  enter: 07:00:00
  itinerary:
    signals: [EE, X4W, BW]
  stops:
  - {platform: '4', arrival: '07:03:00', departure: '07:05:00', min_dwell_s: 60}
- id: FR9503
  vehicle: etr1000
  enter: 07:10:00
  itinerary:
    signals: [EE, X4W, BW]
  stops:
  - {platform: '4', arrival: '07:13:00', departure: '07:15:00', min_dwell_s: 60}
- id: FR9505
  vehicle: etr1000
  enter: 07:20:00
  itinerary:
    signals: [EE, X4W, BW]
  stops:
  - {platform: '4', arrival: '07:23:00', departure: '07:25:00', min_dwell_s: 60}
- id: FR9507
  vehicle: etr1000
  enter: 07:30:00
  itinerary:
    signals: [EE, X4W, BW]
  stops:
  - {platform: '4', arrival: '07:33:00', departure: '07:35:00', min_dwell_s: 60}
- id: FR9509
  vehicle: etr1000
  enter: 07:40:00
  itinerary:
    signals: [EE, X4W, BW]
  stops:
  - {platform: '4', arrival: '07:43:00', departure: '07:45:00', min_dwell_s: 60}
- id: FR9511
  vehicle: etr1000
  enter: 07:50:00
  itinerary:
    signals: [EE, X4W, BW]
  stops:
  - {platform: '4', arrival: '07:53:00', departure: '07:55:00', min_dwell_s: 60}
- id: FR9600
  vehicle: etr1000
  enter: 07:05:00
  itinerary:
    signals: [EW, X1E, BE]
  stops:
  - {platform: '1', arrival: '07:08:00', departure: '07:10:00', min_dwell_s: 60}
- id: FR9602
  vehicle: etr1000
  enter: 07:15:00
  itinerary:
    signals: [EW, X1E, BE]
  stops:
  - {platform: '1', arrival: '07:18:00', departure: '07:20:00', min_dwell_s: 60}
- id: FR9604
  vehicle: etr1000
  enter: 07:25:00
  itinerary:
    signals: [EW, X1E, BE]
  stops:
  - {platform: '1', arrival: '07:28:00', departure: '07:30:00', min_dwell_s: 60}
- id: FR9606
  vehicle: etr1000
  enter: 07:35:00
  itinerary:
    signals: [EW, X1E, BE]
  stops:
  - {platform: '1', arrival: '07:38:00', departure: '07:40:00', min_dwell_s: 60}
- id: FR9608
  vehicle: etr1000
  enter: 07:45:00
  itinerary:
    signals: [EW, X1E, BE]
  stops:
  - {platform: '1', arrival: '07:48:00', departure: '07:50:00', min_dwell_s: 60}
- id: FR9610
  vehicle: etr1000
  enter: 07:55:00
  itinerary:
    signals: [EW, X1E, BE]
  stops:
  - {platform: '1', arrival: '07:58:00', departure: '08:00:00', min_dwell_s: 60}
- id: R3101
  vehicle: e464
  enter: 07:02:00
  itinerary:
    signals: [EE, X3W]
  end_platform: '3'
  arrival: 07:06:00
- id: R3102
  vehicle: e464
  formed_by: R3101
  start_platform: '3'
  enter: 07:17:00
  itinerary:
    signals: [X3E, BE]
- id: R3103
  vehicle: e464
  enter: 07:12:00
  itinerary:
    signals: [EE, X6W]
  end_platform: '6'
  arrival: 07:16:00
- id: R3104
  vehicle: e464
  formed_by: R3103
  start_platform: '6'
  enter: 07:27:00
  itinerary:
    signals: [X6E, BE]
- id: R3105
  vehicle: e464
  enter: 07:22:00
  itinerary:
    signals: [EE, X3W]
  end_platform: '3'
  arrival: 07:26:00
- id: R3106
  vehicle: e464
  formed_by: R3105
  start_platform: '3'
  enter: 07:37:00
  itinerary:
    signals: [X3E, BE]
- id: R3107
  vehicle: e464
  enter: 07:32:00
  itinerary:
    signals: [EE, X6W]
  end_platform: '6'
  arrival: 07:36:00
- id: R3108
  vehicle: e464
  formed_by: R3107
  start_platform: '6'
  enter: 07:47:00
  itinerary:
    signals: [X6E, BE]
- id: R3109
  vehicle: e464
  enter: 07:42:00
  itinerary:
    signals: [EE, X3W]
  end_platform: '3'
  arrival: 07:46:00
- id: R3110
  vehicle: e464
  formed_by: R3109
  start_platform: '3'
  enter: 07:57:00
  itinerary:
    signals: [X3E, BE]
- id: R3111
  vehicle: e464
  enter: 07:52:00
  itinerary:
    signals: [EE, X6W]
  end_platform: '6'
  arrival: 07:56:00
- id: R3112
  vehicle: e464
  formed_by: R3111
  start_platform: '6'
  enter: 08:07:00
  itinerary:
    signals: [X6E, BE]
- id: R4101
  vehicle: e464
  enter: 07:07:00
  itinerary:
    signals: [EW, X2E]
  end_platform: '2'
  arrival: 07:11:00
- id: R4102
  vehicle: e464
  formed_by: R4101
  start_platform: '2'
  enter: 07:23:00
  itinerary:
    signals: [X2W, BW]
- id: R4103
  vehicle: e464
  enter: 07:22:00
  itinerary:
    signals: [EW, X5E]
  end_platform: '5'
  arrival: 07:26:00
- id: R4104
  vehicle: e464
  formed_by: R4103
  start_platform: '5'
  enter: 07:38:00
  itinerary:
    signals: [X5W, BW]
- id: R4105
  vehicle: e464
  enter: 07:37:00
  itinerary:
    signals: [EW, X2E]
  end_platform: '2'
  arrival: 07:41:00
- id: R4106
  vehicle: e464
  formed_by: R4105
  start_platform: '2'
  enter: 07:53:00
  itinerary:
    signals: [X2W, BW]
- id: R4107
  vehicle: e464
  enter: 07:52:00
  itinerary:
    signals: [EW, X5E]
  end_platform: '5'
  arrival: 07:56:00
- id: R4108
  vehicle: e464
  formed_by: R4107
  start_platform: '5'
  enter: 08:08:00
  itinerary:
    signals: [X5W, BW]
