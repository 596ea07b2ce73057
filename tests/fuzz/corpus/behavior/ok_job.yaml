# An abstract job: one transition with a fixed duration (fuzz seed).
behavior: job
states: [ready, done]
initial: ready
final: [done]
transitions:
  - from: ready
    to: done
    conditions:
      - {ref: arm, type: arm}
    action:
      duration_s: 4
