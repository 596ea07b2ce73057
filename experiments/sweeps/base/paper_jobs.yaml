# The paper episode in the abstract cost model: the six processes of Setting 1 as textbook
# jobs, each with the task length the learned behaviors take on the simulated robot
# (robot time of the process minus its switch-in move, FCFS run of paper_setting1.yaml as
# calibrated on 2026-12-13; rerun `robosched run ... --scheduler fcfs --trace` after a
# recalibration and update these).
# No geometry: a context switch costs what the sweep's jobs_switch_cost_s says.
name: paper_jobs
jobs:
  - {id: red_1, burst_s: 153.783323999, priority: 3}
  - {id: green_1, burst_s: 155.021102571, priority: 2}
  - {id: blue_1, burst_s: 154.815274232, priority: 1}
  - {id: red_2, burst_s: 150.484475716, priority: 3}
  - {id: green_2, burst_s: 149.470116504, priority: 2}
  - {id: blue_2, burst_s: 152.909779565, priority: 1}
scheduler: sjf
