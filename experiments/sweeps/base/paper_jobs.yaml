# The paper episode in the abstract cost model: the six processes of Setting 1 as textbook
# jobs, each with the task length the learned behaviors take on the simulated robot
# (robot time of the process minus its switch-in move, FCFS run of paper_setting1.yaml as
# calibrated on 2026-12-13 for the reachable workcell; rerun `robosched run ... --scheduler fcfs --trace` after a
# recalibration and update these).
# No geometry: a context switch costs what the sweep's jobs_switch_cost_s says.
name: paper_jobs
jobs:
  - {id: red_1, burst_s: 154.321882098, priority: 3}
  - {id: green_1, burst_s: 154.700781336, priority: 2}
  - {id: blue_1, burst_s: 157.29732088, priority: 1}
  - {id: red_2, burst_s: 149.815598061, priority: 3}
  - {id: green_2, burst_s: 147.405225596, priority: 2}
  - {id: blue_2, burst_s: 152.365790992, priority: 1}
scheduler: sjf
