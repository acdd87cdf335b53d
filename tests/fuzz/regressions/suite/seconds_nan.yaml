# issue 27: a NaN time limit crashed every route in vector::reserve
suite: t
routes:
  - id: a
    map: grid
    time_limit: {policy: fixed, seconds: .nan}
    start: {edge: W0A0}
    end: {edge: B0B1}
