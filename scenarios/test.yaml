suite: test
description: held-out town (roundabout, never in train) and held-out visual conditions
defaults:
  pedestrians: regular
routes:
  - {id: roundabout_arterial, map: roundabout, start: {edge: AWT1}, end: {edge: T2X}, traffic: regular, seed: 201, condition: clear_morning}
  - {id: roundabout_exit_1, map: roundabout, start: {edge: T1RSa}, end: {edge: REaX}, traffic: dense, seed: 202, condition: wet_sunset}
  - {id: roundabout_exit_2, map: roundabout, start: {edge: T1RSa}, end: {edge: RNaNF}, traffic: empty, seed: 203, condition: night}
  - {id: roundabout_exit_3, map: roundabout, start: {edge: T1RSa}, end: {edge: RWaWF}, traffic: regular, seed: 204, condition: fog}
  - {id: roundabout_left_then_exit, map: roundabout, start: {edge: AWT1}, end: {edge: RNaNF}, traffic: dense, seed: 205, condition: clear_morning}
  - {id: roundabout_yield_cross, map: roundabout, start: {edge: XEX}, end: {edge: T2S2}, traffic: regular, seed: 206, condition: night}
