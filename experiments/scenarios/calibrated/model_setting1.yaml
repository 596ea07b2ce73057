# The discrete model choices the calibrated Setting 1 starts from (docs/calibration.md): the
# paper's Setting 1 with preemption at the end of the running segment, which brings the RR
# switch counts near the paper's. `robosched calibrate` fits the continuous parameters on top.
extends: ../paper_setting1.yaml
name: paper_setting1_model
preempt_at: segment_end
