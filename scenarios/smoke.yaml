suite: smoke
description: three short routes in three towns, for tests and the demo
defaults:
  traffic: regular
  pedestrians: low
  condition: clear_noon
routes:
  - id: grid_left
    map: grid
    start: {edge: W0A0}
    end: {edge: B0B1}
    seed: 1
  - id: suburb_left_priority
    map: suburb
    start: {edge: WJ1}
    end: {edge: K1K2}
    seed: 2
  - id: highway_merge
    map: highway
    start: {edge: ASfAS}
    end: {edge: EB2}
    pedestrians: none
    seed: 3
