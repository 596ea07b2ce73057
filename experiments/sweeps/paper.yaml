# The paper's experiment (Groth & Henrich, Sec. 4) as a sweep: both settings (all objects at
# t = 0; one object every 20 s), PS, SJF and RR over quanta 10..200 s, every assignment of the
# priorities 1..3 to the three behaviors, and 100 seeds of object-position and arrival jitter.
# (2 + 20) scheduler configurations x 6 permutations x 2 settings x 100 seeds = 26,400 points.
#   ./robosched sweep experiments/sweeps/paper.yaml -o paper.sqlite
#   ./robosched summarize paper.sqlite --by arrival,scheduler,quantum
name: paper
base: ../scenarios/paper_setting1.yaml
base_seed: 2011
# Arrival patterns, jitter and instances apply to these objects (the bins stay where they are).
task_objects: [cube_red_1, cylinder_green_1, box_blue_1, cube_red_2, cylinder_green_2, box_blue_2]
jitter:
  position_m: 0.01   # x and y of every task object: uniform in [-1 cm, +1 cm]
  arrival_s: 1.0     # every task object's arrival: plus uniform in [0, 1 s)
axes:
  scheduler: [ps, sjf, rr]
  quantum_s: {from: 10, to: 200, step: 10}
  priorities: permutations
  arrival: [start, {every_s: 20}]   # Setting 1, Setting 2
  seeds: {count: 100}
