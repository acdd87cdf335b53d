suite: events
description: one route per scenario event type (the CARLA Leaderboard 2.0's names), on grid, suburb, suburb_overtaking and highway
defaults:
  traffic: regular
  pedestrians: low
  condition: clear_noon
routes:
  # overtaking: a blocked lane, round by the lane beside or the oncoming lane
  - {id: parked_obstacle, map: grid, start: {edge: W1A1}, end: {edge: D1E1}, seed: 401, events: [{type: ParkedObstacle, at: 120}]}
  - {id: parked_obstacle_two_ways, map: suburb_overtaking, start: {edge: K2K3}, end: {edge: K3J3}, seed: 402, events: [{type: ParkedObstacleTwoWays, at: 100}]}
  - {id: accident, map: grid, start: {edge: W2A2}, end: {edge: D2E2}, seed: 403, condition: cloudy, events: [{type: Accident, at: 265}]}
  - {id: accident_two_ways, map: suburb_overtaking, start: {edge: J1K1}, end: {edge: K1K2}, seed: 404, events: [{type: AccidentTwoWays, at: 90}]}
  - {id: construction, map: highway, start: {edge: ANfAN}, end: {edge: WB3a}, pedestrians: none, seed: 405, events: [{type: ConstructionObstacle, at: 620}]}
  - {id: construction_two_ways, map: suburb_overtaking, start: {edge: LJ3}, end: {edge: J3E}, seed: 406, condition: sunset, events: [{type: ConstructionObstacleTwoWays, at: 150}]}
  # emergency brake: a leader brakes, a car cuts in, a pedestrian steps out, a crossing car runs its red or its stop
  - {id: hard_brake, map: suburb, start: {edge: WJ1}, end: {edge: J3E}, seed: 407, events: [{type: HardBreakRoute, at: 300}]}
  - {id: static_cut_in, map: grid, start: {edge: W0A0}, end: {edge: D0E0}, seed: 408, events: [{type: StaticCutIn, at: 130}]}
  - {id: highway_cut_in, map: highway, start: {edge: ASfAS}, end: {edge: EB2}, pedestrians: none, seed: 409, events: [{type: HighwayCutIn, at: 700}]}
  - {id: dynamic_object_crossing, map: grid, start: {edge: W3A3}, end: {edge: D3E3}, seed: 410, traffic: empty, events: [{type: DynamicObjectCrossing, at: 290}]}
  - {id: parking_crossing_pedestrian, map: suburb, start: {edge: WJ1}, end: {edge: J3E}, seed: 411, traffic: empty, condition: cloudy, events: [{type: ParkingCrossingPedestrian, at: 300}]}
  - {id: red_light_runner, map: grid, start: {edge: W1A1}, end: {edge: D1E1}, seed: 412, events: [{type: OppositeVehicleRunningRedLight, at: 200}]}
  - {id: taking_priority, map: suburb, start: {edge: WJ1}, end: {edge: J3E}, seed: 413, events: [{type: OppositeVehicleTakingPriority, at: 400}]}
  # give way: make room for an ambulance from behind
  - {id: emergency_vehicle, map: grid, start: {edge: W2A2}, end: {edge: D2E2}, seed: 414, events: [{type: YieldToEmergencyVehicle, at: 290}]}
