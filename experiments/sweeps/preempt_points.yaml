# Setting 1 of the paper under round robin with the three preemption points
# (docs/scenario-format.md, preempt_at): where the active process may be preempted when its
# slice expires: at once (instant, the default), at the end of its current segment
# (segment_end), or once its gripper is empty (gripper_empty). No jitter: one episode per point.
# 8 quanta x 3 preemption points = 24 points. The README's plot of total time against mean
# wait, with the paper's RR points (from the table's paper columns):
#   ./robosched sweep experiments/sweeps/preempt_points.yaml -o preempt.csv
#   ./robosched table --format csv -q > table.csv
#   /usr/bin/python3 experiments/plot_sweep.py tradeoff preempt.csv docs/preempt_points.png \
#       --paper table.csv
name: preempt_points
base: ../scenarios/paper_setting1.yaml
axes:
  scheduler: rr
  quantum_s: {from: 20, to: 160, step: 20}
  preempt_at: [instant, segment_end, gripper_empty]
