suite: multimodal_train
description: choice points with two right answers, for demonstrations - a car standing on the middle lane of Harbour Boulevard, passed on the left or the right as the teacher's per-episode style says (town boulevard)
defaults:
  map: boulevard
  traffic: regular
  pedestrians: low
  teacher_style: random
routes:
  - {id: mm_east_a, start: {edge: WB1, lane: 2}, end: {edge: B3E}, seed: 501, condition: clear_noon,
     events: [{type: ParkedObstacle, at: 180, side: either}, {type: ParkedObstacle, at: 640, side: either}]}
  - {id: mm_east_b, start: {edge: WB1, lane: 2}, end: {edge: B3E}, seed: 502, condition: cloudy,
     events: [{type: Accident, at: 260, side: either}, {type: ConstructionObstacle, at: 1100, side: either}]}
  - {id: mm_east_c, start: {edge: WB1, lane: 2}, end: {edge: B3E}, seed: 503, condition: sunset, traffic: dense,
     events: [{type: ParkedObstacle, at: 320, side: either}, {type: Accident, at: 700, side: either}]}
  - {id: mm_east_d, start: {edge: WB1, lane: 2}, end: {edge: B3E}, seed: 504, condition: rain,
     events: [{type: ConstructionObstacle, at: 150, side: either}, {type: ParkedObstacle, at: 1150, side: either}]}
  - {id: mm_west_a, start: {edge: EB3, lane: 2}, end: {edge: B1W}, seed: 505, condition: clear_noon,
     events: [{type: ParkedObstacle, at: 200, side: either}, {type: ParkedObstacle, at: 620, side: either}]}
  - {id: mm_west_b, start: {edge: EB3, lane: 2}, end: {edge: B1W}, seed: 506, condition: cloudy, traffic: dense,
     events: [{type: Accident, at: 300, side: either}, {type: ParkedObstacle, at: 1050, side: either}]}
  - {id: mm_west_c, start: {edge: EB3, lane: 2}, end: {edge: B1W}, seed: 507, condition: sunset,
     events: [{type: ConstructionObstacle, at: 240, side: either}, {type: Accident, at: 1120, side: either}]}
  - {id: mm_west_d, start: {edge: EB3, lane: 2}, end: {edge: B1W}, seed: 508, condition: rain,
     events: [{type: ParkedObstacle, at: 350, side: either}, {type: ConstructionObstacle, at: 700, side: either}]}
