suite: osm
description: routes on a network converted from OpenStreetMap and shipped with SUMO (not authored here)
defaults:
  map: "sumo:tools/game/DRT/osm.net.xml"
  traffic: regular
  pedestrians: none
  condition: clear_noon
routes:
  - {id: osm_a, start: {edge: "143308552#1"}, end: {edge: "142575704#14"}, seed: 301}
  - {id: osm_b, start: {edge: "142575704#0"}, end: {edge: "-318210373#1"}, seed: 302}
  - {id: osm_c, start: {edge: "-143308493#2"}, end: {edge: "-314415495#0"}, seed: 303}
  - {id: osm_d, start: {edge: "26991766#5"}, end: {edge: "-143308493#2"}, seed: 304, traffic: dense}
  - {id: osm_e, start: {edge: "-318210378#4"}, end: {edge: "670062907#6"}, seed: 305}
  - {id: osm_f, start: {edge: "-52081075#8"}, end: {edge: "-190083616"}, seed: 306, traffic: dense}
