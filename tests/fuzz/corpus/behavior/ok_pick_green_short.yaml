# experiments/behaviors/pick_green.yaml cut to three samples per action (fuzz seed).
behavior: pick_green
states: [start, reached, grasped, carried, done]
initial: start
final: [done]
transitions:
  - from: start
    to: reached
    conditions:
      - {ref: part, type: cylinder, features: {color: green}, applied: {pick_green: {at_most: 0}}}
      - {ref: arm, type: arm}
      - {ref: gripper, type: gripper}
    action:
      frame: {kind: transfer, from: arm, to: part, from_hull_m: 0.05, to_hull_m: 0.1}
      samples:
        - [0.0000, -0.214339, 0.000000, -0.000000, 0.000000, 0.794012, 0.000000, 0.607903, 0]
        - [0.2000, -0.223291, 0.000000, 0.002291, 0.000000, 0.794012, 0.000000, 0.607903, 0]
        - [0.4000, -0.232172, 0.000000, 0.004577, 0.000000, 0.794012, 0.000000, 0.607903, 0]
  - from: reached
    to: grasped
    conditions:
      - {ref: part, type: cylinder, features: {color: green}, applied: {pick_green: {at_most: 0}}}
      - {ref: arm, type: arm}
      - {ref: gripper, type: gripper}
    action:
      frame: {kind: object, object: part}
      samples:
        - [0.0000, 0.000000, 0.000000, 0.150000, 0.000000, 1.000000, 0.000000, 0.000000, 0]
        - [0.2000, 0.000000, 0.000000, 0.112500, 0.000000, 1.000000, 0.000000, 0.000000, 1]
        - [0.4000, 0.000000, 0.000000, 0.075000, 0.000000, 1.000000, 0.000000, 0.000000, 1]
      tools:
        - {sample: 1, command: close, object: part}
  - from: grasped
    to: carried
    conditions:
      - {ref: part, type: cylinder, features: {color: green}, applied: {pick_green: {at_most: 0}}}
      - {ref: bin, type: bin, features: {color: green}}
      - {ref: arm, type: arm}
      - {ref: gripper, type: gripper}
    action:
      frame: {kind: transfer, from: part, to: bin, from_hull_m: 0.1, to_hull_m: 0.16}
      samples:
        - [0.0000, -0.566951, -0.000000, 0.149959, 0.005318, 0.889108, -0.457551, -0.010334, 1]
        - [0.2000, -0.523812, 0.000000, 0.157404, 0.005318, 0.889108, -0.457551, -0.010334, 1]
        - [0.4000, -0.480676, 0.000000, 0.164832, 0.005318, 0.889108, -0.457551, -0.010334, 1]
  - from: carried
    to: done
    conditions:
      - {ref: bin, type: bin, features: {color: green}}
      - {ref: arm, type: arm}
      - {ref: gripper, type: gripper}
    action:
      frame: {kind: object, object: bin}
      samples:
        - [0.0000, 0.000000, 0.000000, 0.220000, 0.000000, 1.000000, 0.000000, 0.000000, 1]
        - [0.2000, 0.000000, 0.000000, 0.182500, 0.000000, 1.000000, 0.000000, 0.000000, 1]
        - [0.4000, 0.000000, 0.000000, 0.145000, 0.000000, 1.000000, 0.000000, 0.000000, 1]
      tools:
        - {sample: 1, command: open}
