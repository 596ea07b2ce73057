# Priority scheduling (PS) with the shipped pick-and-place behaviors: pick_red starts at t = 0;
# a blue box is reported at t = 90 s (while pick_red carries its cube) and pick_blue (the more important behavior) preempts
# pick_red in the middle of its trajectory. The red cube in the gripper (if already grasped)
# goes to a deploy slot and is regrasped when pick_red resumes from where it stopped.
# Units: metres, seconds, radians; orientations are quaternions (w, x, y, z).
name: pick_place_preempt
robot:
  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}   # TCP pointing down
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
  - {file: ../behavior/ok_pick_red_short.yaml, priority: 2}
  - {file: ../behavior/ok_pick_blue_short.yaml, priority: 1}
objects:
  - {id: bin_red, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, 0.52, 0.04]}, features: {color: red}}
  - {id: bin_blue, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, -0.52, 0.04]}, features: {color: blue}}
  - {id: cube_red_1, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.48, 0.18, 0.025]}, features: {color: red}}
  - {id: box_blue_1, type: box, size: [0.05, 0.05, 0.05], pose: {position: [0.50, -0.22, 0.025]}, features: {color: blue}, arrival_s: 90}
scheduler: ps
