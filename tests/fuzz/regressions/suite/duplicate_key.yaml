# issue 27: the last of two keys won
suite: t
routes:
  - id: a
    map: grid
    map: suburb
    start: {edge: W0A0}
    end: {edge: B0B1}
