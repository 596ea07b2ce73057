name: bad
jobs:
  - {id: A, arrival_s: 0, burst_s: -5}
scheduler: rr
quantum_s: 2
