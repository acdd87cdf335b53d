suite: val
description: validation routes in the training towns, other seeds and densities
defaults:
  pedestrians: regular
routes:
  - {id: grid_straight_east, map: grid, start: {edge: W1A1}, end: {edge: D1E1}, traffic: dense, seed: 111, condition: cloudy}
  - {id: grid_two_lefts, map: grid, start: {edge: NAA3}, end: {edge: B3NB}, traffic: regular, seed: 114, condition: clear_noon}
  - {id: grid_around_block, map: grid, start: {edge: B1C1}, end: {edge: B1B2}, traffic: empty, seed: 116, condition: sunset}
  - {id: suburb_stop_crossing, map: suburb, start: {edge: SL}, end: {edge: K2C}, traffic: regular, seed: 122, condition: clear_noon}
  - {id: suburb_lakeview, map: suburb, start: {edge: EJ3}, end: {edge: LS}, traffic: dense, seed: 124, condition: rain}
  - {id: highway_bridge_exit, map: highway, start: {edge: WB0d}, end: {edge: BSBSf}, traffic: regular, pedestrians: none, seed: 135, condition: cloudy}
  - {id: highway_bridge_merge, map: highway, start: {edge: ASfAS}, end: {edge: WB3a}, traffic: dense, pedestrians: none, seed: 136, condition: clear_noon}
