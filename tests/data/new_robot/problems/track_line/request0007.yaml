group_name: manipulator
planner_id: RRTConnect
allowed_planning_time: 10
num_planning_attempts: 1
max_velocity_scaling_factor: 0
max_acceleration_scaling_factor: 0
workspace_parameters:
  min_corner: [-3, -3, -3]
  max_corner: [3, 3, 3]
  header: {frame_id: ''}
start_state:
  joint_state:
    name: [track_joint, joint_a1, joint_a2, joint_a3, joint_a4, joint_a5, joint_a6]
    position: [2.680107434, 0.159484778, -2.382195693, -1.045710351, 4.50025986, -0.743121963,
      -0.74480964]
goal_constraints:
- joint_constraints:
  - {joint_name: track_joint, position: 2.077629849, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a1, position: 1.981573982, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a2, position: -1.3657319, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a3, position: 2.0424615, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a4, position: 3.098218299, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a5, position: -0.800635123, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a6, position: -2.505508506, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
