suite: train
description: routes for collecting demonstrations; towns grid, suburb and highway
defaults:
  pedestrians: regular
routes:
  # grid: signals, turn bays, crossings
  - {id: grid_straight_east, map: grid, start: {edge: W1A1}, end: {edge: D1E1}, traffic: regular, seed: 11, condition: clear_noon}
  - {id: grid_left_bay, map: grid, start: {edge: W0A0}, end: {edge: B0B1}, traffic: dense, seed: 12, condition: cloudy}
  - {id: grid_right_crossing, map: grid, start: {edge: SBB0}, end: {edge: C0D0}, traffic: regular, seed: 13, condition: sunset}
  - {id: grid_two_lefts, map: grid, start: {edge: NAA3}, end: {edge: B3NB}, traffic: empty, seed: 14, condition: rain}
  - {id: grid_straight_south, map: grid, start: {edge: NCC3}, end: {edge: C0SC}, traffic: dense, seed: 15, condition: clear_noon}
  - {id: grid_around_block, map: grid, start: {edge: B1C1}, end: {edge: B1B2}, traffic: regular, seed: 16, condition: cloudy}
  # suburb: priority, stop and yield junctions, curves
  - {id: suburb_main_street, map: suburb, start: {edge: WJ1}, end: {edge: J3E}, traffic: regular, seed: 21, condition: clear_noon}
  - {id: suburb_stop_crossing, map: suburb, start: {edge: SL}, end: {edge: K2C}, traffic: dense, seed: 22, condition: sunset}
  - {id: suburb_crescent, map: suburb, start: {edge: NC}, end: {edge: J1W}, traffic: regular, seed: 23, condition: rain}
  - {id: suburb_lakeview, map: suburb, start: {edge: EJ3}, end: {edge: LS}, traffic: empty, seed: 24, condition: cloudy}
  - {id: suburb_right_before_left, map: suburb, start: {edge: WJ1}, end: {edge: K1K2}, traffic: regular, seed: 25, condition: clear_noon}
  # highway: merges, ramps
  - {id: highway_on_ramp, map: highway, start: {edge: ASfAS}, end: {edge: EB2}, traffic: regular, pedestrians: none, seed: 31, condition: clear_noon}
  - {id: highway_off_ramp, map: highway, start: {edge: EB0d}, end: {edge: ASASf}, traffic: dense, pedestrians: none, seed: 32, condition: cloudy}
  - {id: highway_west_merge, map: highway, start: {edge: ANfAN}, end: {edge: WB3a}, traffic: regular, pedestrians: none, seed: 33, condition: sunset}
  - {id: highway_cross_lanes, map: highway, start: {edge: EB1a}, end: {edge: EBoffB}, traffic: dense, pedestrians: none, seed: 34, condition: rain}
