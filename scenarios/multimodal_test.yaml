suite: multimodal_test
description: held-out choice points - a car standing on the middle lane of Grand Avenue (town roundabout, never in train) in held-out visual conditions, passed on the left or the right; report collisions at them and the distance of the modes taken from the teacher's
defaults:
  map: roundabout
  traffic: regular
  pedestrians: low
  teacher_style: random
routes:
  - {id: mmt_east_a, start: {edge: AWT1, lane: 2}, end: {edge: T2AE}, seed: 601, condition: clear_morning,
     events: [{type: ParkedObstacle, at: 150, side: either}, {type: Accident, at: 600, side: either}]}
  - {id: mmt_east_b, start: {edge: AWT1, lane: 2}, end: {edge: T2AE}, seed: 602, condition: wet_sunset,
     events: [{type: ConstructionObstacle, at: 200, side: either}, {type: ParkedObstacle, at: 700, side: either}]}
  - {id: mmt_east_c, start: {edge: AWT1, lane: 2}, end: {edge: T2AE}, seed: 603, condition: fog, traffic: dense,
     events: [{type: Accident, at: 120, side: either}, {type: ParkedObstacle, at: 520, side: either}]}
  - {id: mmt_west_a, start: {edge: AET2, lane: 2}, end: {edge: T1AW}, seed: 604, condition: clear_morning,
     events: [{type: ParkedObstacle, at: 180, side: either}, {type: ConstructionObstacle, at: 650, side: either}]}
  - {id: mmt_west_b, start: {edge: AET2, lane: 2}, end: {edge: T1AW}, seed: 605, condition: night,
     events: [{type: Accident, at: 240, side: either}, {type: ParkedObstacle, at: 560, side: either}]}
  - {id: mmt_west_c, start: {edge: AET2, lane: 2}, end: {edge: T1AW}, seed: 606, condition: wet_sunset, traffic: dense,
     events: [{type: ParkedObstacle, at: 130, side: either}, {type: Accident, at: 700, side: either}]}
