# Two textbook jobs under round robin with zero switch cost (a classic CPU-scheduling case).
# By hand, q = 2 s: | A 0-2 | B 2-4 | A 4-6 | B 6-7 | A 7-8 |
#   A: waiting 3, turnaround 8, response 0;  B: waiting 3, turnaround 6, response 1.
name: two_jobs_rr
jobs:
  - {id: A, arrival_s: 0, burst_s: 5}
  - {id: B, arrival_s: 1, burst_s: 3}
scheduler: rr
quantum_s: 2
