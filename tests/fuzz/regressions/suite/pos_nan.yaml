# issue 27: pos .nan passed and SUMO asserted
suite: t
routes:
  - id: a
    map: grid
    start: {edge: W0A0, pos: .nan}
    end: {edge: B0B1}
