behavior: job
states: [ready, done]
initial: ready
final: [finished]
transitions:
  - from: ready
    to: done
    conditions:
      - {ref: arm, type: arm}
    action:
      duration_s: 4
