# The pick-and-place example (experiments/scenarios/examples/02_pick_place_preempt.yaml) on
# overlap_arm.urdf, a robot whose links forearm_link and wrist_2_link always overlap: it
# validates only with overlap_arm.srdf (--srdf, or robot.srdf) or robot.allowed_collisions.
# Units: metres, seconds, radians; orientations are quaternions (w, x, y, z).
name: pick_place_overlap_arm
robot:
  urdf: overlap_arm.urdf
  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}   # TCP pointing down
  home_joints: [0, 0.3, 1.6, 0, 1.2, 0]
  # A gripper that is not in the URDF: the TCP 0.12 m beyond the flange, its palm a box.
  tcp: {link: flange_link, offset: {position: [0, 0, 0.12], orientation: [1, 0, 0, 0]}}
  tool_geometry:
    - {box: [0.08, 0.03, 0.04], pose: {position: [0, 0, 0.04]}}
  linear_speed_m_per_s: 0.01
  angular_speed_rad_per_s: 0.5
  grasp_s: 2.0
  release_s: 2.0
deploy_areas:
  - id: deploy
    pose: {position: [0.25, -0.05, 0.025]}
    slots: 2
    pitch_m: 0.08
behaviors:
  - {file: ../../../../experiments/behaviors/pick_red.yaml, priority: 2}
  - {file: ../../../../experiments/behaviors/pick_blue.yaml, priority: 1}
objects:
  - {id: bin_red, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, 0.52, 0.04]}, features: {color: red}}
  - {id: bin_blue, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, -0.52, 0.04]}, features: {color: blue}}
  - {id: cube_red_1, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.48, 0.18, 0.025]}, features: {color: red}}
  - {id: box_blue_1, type: box, size: [0.05, 0.05, 0.05], pose: {position: [0.50, -0.22, 0.025]}, features: {color: blue}, arrival_s: 90}
scheduler: ps
