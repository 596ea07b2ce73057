# Calibrated by robosched calibrate (docs/calibration.md):
#   robosched calibrate experiments/scenarios/calibrated/model_setting1.yaml experiments/scenarios/calibrated/model_setting2.yaml --measured experiments/measured/paper_table.csv --fit robot.linear_speed_m_per_s,robot.angular_speed_rad_per_s,robot.grasp_s --switch-weight 0.5 --loss-scale 0.15 -o experiments/scenarios/calibrated/paper_setting1.yaml -o experiments/scenarios/calibrated/paper_setting2.yaml --report experiments/scenarios/calibrated/paper_report.json
# Fitted values (+- one standard deviation):
#   robot.linear_speed_m_per_s = 0.0132363 +- 0.0306228 m/s
#   robot.angular_speed_rad_per_s = 0.0545884 +- 0.128475 rad/s
#   robot.grasp_s = 0 +- 729.147 s
# median |sim/measured - 1| over 42 timing cells: 0.242; worst: setting 2 rr(20) wait_s +5.553
extends: model_setting1.yaml
robot:
  linear_speed_m_per_s: 0.013236307724240635
  angular_speed_rad_per_s: 0.05458837363584302
  grasp_s: 0
