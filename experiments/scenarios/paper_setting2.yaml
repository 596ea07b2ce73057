# The paper's Section 4, Setting 2: the same resources added one by one every 20 s (bins are there from the start).
# Units: metres, seconds, radians; orientations are quaternions (w, x, y, z).
# Behaviors are learned from experiments/demos on every run.
# Reading of the table (docs/paper-reading.md): each behavior runs one process at a time
# (instance_limit: 1); its second process is created when the first terminates.
# Calibration (docs/paper-reading.md): bins in three corners of the table area, so that the
# robot travels far between tasks; every job fits into one 160 s slice (RR(160): 5 switches).
name: paper_setting2
robot:
  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}   # TCP pointing down
  linear_speed_m_per_s: 0.01
  angular_speed_rad_per_s: 0.5
  grasp_s: 2.0
  release_s: 2.0
deploy_areas:
  - id: deploy
    pose: {position: [0.25, -0.05, 0.025]}
    slots: 4
    pitch_m: 0.08
behaviors:
  - {demo: ../demos/pick_red, priority: 3, instance_limit: 1}
  - {demo: ../demos/pick_green, priority: 2, instance_limit: 1}
  - {demo: ../demos/pick_blue, priority: 1, instance_limit: 1}
objects:
  - {id: bin_red, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.25, 0.55, 0.04]}, features: {color: red}}
  - {id: bin_green, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.75, 0.55, 0.04]}, features: {color: green}}
  - {id: bin_blue, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.75, -0.55, 0.04]}, features: {color: blue}}
  - {id: cube_red_1, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.575, 0.235, 0.025]}, features: {color: red}, arrival_s: 0}
  - {id: cylinder_green_1, type: cylinder, size: [0.06, 0.06, 0.06], pose: {position: [0.715, 0.07, 0.03]}, features: {color: green}, arrival_s: 20}
  - {id: box_blue_1, type: box, size: [0.05, 0.05, 0.05], pose: {position: [0.41, -0.27, 0.025], orientation: [0.9659258, 0, 0, 0.2588190]}, features: {color: blue}, arrival_s: 40}
  - {id: cube_red_2, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.495, 0.17, 0.025], orientation: [0.9238795, 0, 0, 0.3826834]}, features: {color: red}, arrival_s: 60}
  - {id: cylinder_green_2, type: cylinder, size: [0.06, 0.06, 0.06], pose: {position: [0.61, 0.09, 0.03]}, features: {color: green}, arrival_s: 80}
  - {id: box_blue_2, type: box, size: [0.05, 0.05, 0.05], pose: {position: [0.485, -0.20, 0.025]}, features: {color: blue}, arrival_s: 100}
