# The discrete model choices the calibrated Setting 1 starts from (docs/calibration.md): the
# paper's Setting 1 with preemption at the end of the running segment (brings the RR switch
# counts near the paper's) and deposits in the nearest free deploy slot. `robosched calibrate`
# fits the continuous parameters on top. Jobs still start from home (connect_from: current
# would need a layout of its own: docs/paper-reading.md, "Where a job starts from").
extends: ../paper_setting1.yaml
name: paper_setting1_model
preempt_at: segment_end
deploy: nearest_free
