# The discrete model choices the calibrated Setting 2 starts from (docs/calibration.md): those
# of Setting 1 (preemption at the end of the running segment, deposits in the nearest free
# slot) and round robin serving a new process at the next slice end (rr_new_process: head),
# which Setting 2's low RR waits suggest (docs/paper-reading.md). `robosched calibrate` fits
# the continuous parameters on top.
extends: ../paper_setting2.yaml
name: paper_setting2_model
preempt_at: segment_end
deploy: nearest_free
rr_new_process: head
