suite: bench
description: what roadschool bench measures; grid_regular is the reference, one route per town for memory
defaults:
  traffic: regular
  pedestrians: none
  seed: 1
routes:
  - {id: grid_regular, map: grid, start: {edge: W1A1}, end: {edge: D1E1}}
  - {id: suburb_regular, map: suburb, start: {edge: WJ1}, end: {edge: J3E}}
  - {id: roundabout_regular, map: roundabout, start: {edge: AWT1}, end: {edge: T2X}}
  - {id: highway_regular, map: highway, start: {edge: ASfAS}, end: {edge: EB2}}
