# The paper's Section 4, Setting 1: resources for two processes of every behavior at t = 0.
# Units: metres, seconds, radians; orientations are quaternions (w, x, y, z).
# Behaviors are learned from experiments/demos on every run.
# Reading of the table (docs/paper-reading.md): each behavior runs one process at a time
# (instance_limit: 1); its second process is created when the first terminates.
# Calibration (docs/paper-reading.md): everything within the KUKA LWR 4's reach (base at the
# origin). Bins on an arc 0.60-0.66 m from the base (red +75 deg, green +10 deg, blue -75 deg;
# red and blue far from home, so the robot travels far between tasks); the objects nearer the
# robot (0.43-0.63 m from the base), the two of a colour at the same distance from their bin
# (red 0.43 m, green 0.37 m, blue 0.31 m), every object >= 0.12 m from every other and
# >= 0.11 m from every bin wall; the deploy row on the arc (0.62-0.63 m, -31 to -9 deg) between
# the green and blue bins, off the transfer paths. Every job fits into one 160 s slice
# (RR(160): 5 switches); `robosched validate` passes every table schedule (PS, SJF, RR(20-160)).
name: paper_setting1
robot:
  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}   # TCP pointing down
  linear_speed_m_per_s: 0.01
  angular_speed_rad_per_s: 0.5
  grasp_s: 2.0
  release_s: 2.0
deploy_areas:
  - id: deploy
    pose: {position: [0.542, -0.325, 0.03], orientation: [0.8191520, 0, 0, 0.5735764]}   # yaw 70 deg: slots along the arc; z = the tallest object's half height
    slots: 4
    pitch_m: 0.08
# transfer: paper learns the transfers in the paper's own frame (Sec. 3.2); this workcell and
# the table are laid out for it (docs/paper-reading.md). New demonstrations default to progress.
behaviors:
  - {demo: ../demos/pick_red, transfer: paper, priority: 3, instance_limit: 1}
  - {demo: ../demos/pick_green, transfer: paper, priority: 2, instance_limit: 1}
  - {demo: ../demos/pick_blue, transfer: paper, priority: 1, instance_limit: 1}
objects:
  - {id: bin_red, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.155, 0.58, 0.04]}, features: {color: red}}
  - {id: bin_green, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.65, 0.115, 0.04]}, features: {color: green}}
  - {id: bin_blue, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.155, -0.58, 0.04]}, features: {color: blue}}
  - {id: cube_red_1, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.489, 0.308, 0.025]}, features: {color: red}}
  - {id: cylinder_green_1, type: cylinder, size: [0.06, 0.06, 0.06], pose: {position: [0.461, 0.433, 0.03]}, features: {color: green}}
  - {id: box_blue_1, type: box, size: [0.05, 0.05, 0.05], pose: {position: [0.421, -0.419, 0.025], orientation: [0.9659258, 0, 0, 0.2588190]}, features: {color: blue}}
  - {id: cube_red_2, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.376, 0.211, 0.025], orientation: [0.9238795, 0, 0, 0.3826834]}, features: {color: red}}
  - {id: cylinder_green_2, type: cylinder, size: [0.06, 0.06, 0.06], pose: {position: [0.348, 0.329, 0.03]}, features: {color: green}}
  - {id: box_blue_2, type: box, size: [0.05, 0.05, 0.05], pose: {position: [0.333, -0.325, 0.025]}, features: {color: blue}}
