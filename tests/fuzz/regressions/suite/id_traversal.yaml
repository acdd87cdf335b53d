# issue 27: a route id that is a path wrote outside the output folder
suite: t
routes:
  - id: ../../escaped
    map: grid
    start: {edge: W0A0}
    end: {edge: B0B1}
