# Round robin (20 s slices) with the three shipped pick-and-place behaviors and two deploy areas
# on opposite sides of the table, one beside the red bin, one beside the blue bin. A slice
# expiry while a process carries its part sets the part down; with `deploy: nearest_free` it
# goes to the free slot, in either area, that makes the switch shortest: the move from the TCP to
# the slot plus the move on to the next process's regrasp or pose. Both areas are used; the run
# takes 2,530 s against 3,014 s with `deploy: fixed_row` (the default: always the first free
# slot of deploy_red). `robosched validate` passes it on the LWR 4. The trace (--trace) names
# every deposit's slot: `cube_red_1 -> deploy_blue[1] (57.0 s)`.
# Units: metres, seconds, radians; orientations are quaternions (w, x, y, z).
name: two_deploy_areas
robot:
  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}   # TCP pointing down
  linear_speed_m_per_s: 0.01
  angular_speed_rad_per_s: 0.5
  grasp_s: 2.0
  release_s: 2.0
deploy_areas:
  # Rows of two slots, each turned 30 deg about z (yaw) towards the middle of the table: the
  # slots run along the row's local x axis and a deposited object is turned with its row.
  - id: deploy_red
    pose: {position: [0.50, 0.40, 0.025], orientation: [0.9659258, 0, 0, -0.2588190]}
    slots: 2
    pitch_m: 0.08
  - id: deploy_blue
    pose: {position: [0.50, -0.40, 0.025], orientation: [0.9659258, 0, 0, 0.2588190]}
    slots: 2
    pitch_m: 0.08
deploy: nearest_free
behaviors:
  - {file: ../../behaviors/pick_red.yaml}
  - {file: ../../behaviors/pick_blue.yaml}
  - {file: ../../behaviors/pick_green.yaml}
objects:
  - {id: bin_red, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, 0.52, 0.04]}, features: {color: red}}
  - {id: bin_blue, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, -0.52, 0.04]}, features: {color: blue}}
  - {id: cube_red_1, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.48, 0.18, 0.025]}, features: {color: red}}
  - {id: box_blue_1, type: box, size: [0.05, 0.05, 0.05], pose: {position: [0.50, -0.22, 0.025]}, features: {color: blue}}
  - {id: bin_green, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.65, 0.0, 0.04]}, features: {color: green}}
  - {id: cylinder_green_1, type: cylinder, size: [0.05, 0.05, 0.05], pose: {position: [0.40, 0.0, 0.025]}, features: {color: green}}
scheduler: rr
quantum_s: 20
