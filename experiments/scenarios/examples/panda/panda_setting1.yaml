# The paper's Setting 1 (../../paper_setting1.yaml: same objects, bins, deploy row and
# behaviors) on a Franka Emika Panda described by its own URDF (OBJ collision meshes,
# package:// paths) and an SRDF written for it (panda.srdf). The base placement was found with
#   robosched reach experiments/scenarios/examples/panda/panda_setting1.yaml --suggest-base
# (docs/robot-model.md, "Your own robot"). Needs ../shared/robots/ beside the checkout.
# Units: metres, seconds, radians; orientations are quaternions (w, x, y, z).
name: panda_setting1
robot:
  # The Panda as shipped (not part of this repository: ../shared/robots/ next to the checkout).
  urdf: ../../../../../shared/robots/franka_panda_pybullet/panda.urdf
  srdf: panda.srdf
  base: {position: [-0.10, 0.0, 0.0]}  # from reach --suggest-base (worst margin 0.56 -> 0.85 rad)
  home_joints: home                    # the SRDF's group_state: IK seed for the home pose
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
  - {demo: ../../../demos/pick_red, transfer: paper, priority: 3, instance_limit: 1}
  - {demo: ../../../demos/pick_green, transfer: paper, priority: 2, instance_limit: 1}
  - {demo: ../../../demos/pick_blue, transfer: paper, priority: 1, instance_limit: 1}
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
