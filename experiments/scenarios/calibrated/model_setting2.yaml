# The discrete model choices the calibrated Setting 2 starts from (docs/calibration.md): the
# paper's Setting 2 with preemption at the end of the running segment, which brings the RR
# switch counts near the paper's. `robosched calibrate` fits the continuous parameters on top.
extends: ../paper_setting2.yaml
name: paper_setting2_model
preempt_at: segment_end
