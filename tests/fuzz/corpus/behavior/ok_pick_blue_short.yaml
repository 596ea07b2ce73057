# experiments/behaviors/pick_blue.yaml cut to three samples per action (fuzz seed).
behavior: pick_blue
states: [start, reached, grasped, carried, done]
initial: start
final: [done]
transitions:
  - from: start
    to: reached
    conditions:
      - {ref: part, type: box, features: {color: blue}, applied: {pick_blue: {at_most: 0}}}
      - {ref: arm, type: arm}
      - {ref: gripper, type: gripper}
    action:
      frame: {kind: transfer, from: arm, to: part, from_hull_m: 0.05, to_hull_m: 0.1}
      samples:
        - [0.0000, -0.179901, -0.000000, 0.000000, 0.313272, 0.678440, 0.529710, 0.401231, 0]
        - [0.2000, -0.181923, 0.000000, 0.004230, 0.313272, 0.678440, 0.529710, 0.401231, 0]
        - [0.4000, -0.183891, -0.000000, 0.008452, 0.313272, 0.678440, 0.529710, 0.401231, 0]
  - from: reached
    to: grasped
    conditions:
      - {ref: part, type: box, features: {color: blue}, applied: {pick_blue: {at_most: 0}}}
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
      - {ref: part, type: box, features: {color: blue}, applied: {pick_blue: {at_most: 0}}}
      - {ref: bin, type: bin, features: {color: blue}}
      - {ref: arm, type: arm}
      - {ref: gripper, type: gripper}
    action:
      frame: {kind: transfer, from: part, to: bin, from_hull_m: 0.1, to_hull_m: 0.16}
      samples:
        - [0.0000, -0.777112, 0.000000, 0.149884, -0.016433, 0.550384, 0.834679, -0.010836, 1]
        - [0.2000, -0.724256, 0.000653, 0.151118, -0.016433, 0.550384, 0.834679, -0.010836, 1]
        - [0.4000, -0.671268, 0.002551, 0.152757, -0.016433, 0.550384, 0.834679, -0.010836, 1]
  - from: carried
    to: done
    conditions:
      - {ref: bin, type: bin, features: {color: blue}}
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
