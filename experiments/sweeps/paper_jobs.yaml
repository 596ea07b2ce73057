# The paper's experiment in the abstract cost model (base/paper_jobs.yaml: six jobs with the
# learned task lengths, no geometry): the benchmark workload for points per second.
# Each dispatch costs jobs_switch_cost_s x switch_cost_factor seconds of robot time; 51 s is
# the mean of what a switch between two pick-and-place processes costs on the simulated robot
# (30.9-64.5 s, five switches of an FCFS run of Setting 1).
# 22 scheduler configurations x 2 settings x 5 switch-cost factors x 3 speeds x 100 seeds
# = 66,000 points.
name: paper_jobs
base: base/paper_jobs.yaml
base_seed: 2011
jobs_switch_cost_s: 51
jitter:
  arrival_s: 1.0
axes:
  scheduler: [ps, sjf, rr]
  quantum_s: {from: 10, to: 200, step: 10}
  arrival: [start, {every_s: 20}]
  switch_cost_factor: [0, 0.5, 1, 2, 4]
  speed_factor: [0.5, 1, 2]
  seeds: {count: 100}
