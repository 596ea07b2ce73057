# Calibrated by robosched calibrate (docs/calibration.md):
#   robosched calibrate experiments/scenarios/calibrated/model_setting1.yaml experiments/scenarios/calibrated/model_setting2.yaml --measured experiments/measured/paper_table.csv --fit robot.linear_speed_m_per_s,robot.angular_speed_rad_per_s,robot.grasp_s,robot.switch_overhead_s,robot.linear_accel_m_per_s2,robot.angular_accel_rad_per_s2,robot.release_s --switch-weight 0.5 --starts 12 --loss-scale 0.15 -o experiments/scenarios/calibrated/paper_setting1.yaml -o experiments/scenarios/calibrated/paper_setting2.yaml --report experiments/scenarios/calibrated/paper_report.json
# Fitted values (+- one standard deviation):
#   robot.linear_speed_m_per_s = 0.0340335 +- n/a m/s
#   robot.angular_speed_rad_per_s = 1.79148 +- n/a rad/s
#   robot.grasp_s = 0 +- n/a s
#   robot.switch_overhead_s = 18.0349 +- n/a s
#   robot.linear_accel_m_per_s2 = 2.74698 +- n/a m/s^2
#   robot.angular_accel_rad_per_s2 = 0.0151156 +- n/a rad/s^2
#   robot.release_s = 0 +- n/a s
# median |sim/measured - 1| over 42 timing cells: 0.110; worst: setting 1 rr(20) wait_s +1.508
extends: model_setting2.yaml
robot:
  linear_speed_m_per_s: 0.03403350312860065
  angular_speed_rad_per_s: 1.7914773127446286
  grasp_s: 0
  switch_overhead_s: 18.034870066303004
  linear_accel_m_per_s2: 2.746976948706131
  angular_accel_rad_per_s2: 0.0151156318197411
  release_s: 0
