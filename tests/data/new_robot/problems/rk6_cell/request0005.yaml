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
    name: [joint_a1, joint_a2, joint_a3, joint_a4, joint_a5, joint_a6]
    position: [1.703373645, -1.789905905, -0.091525541, 2.980054813, 1.596680499,
      -2.697009166]
goal_constraints:
- joint_constraints:
  - {joint_name: joint_a1, position: 0.205494472, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a2, position: -2.243176209, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a3, position: 0.107924048, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a4, position: -1.919579903, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a5, position: -1.808235719, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a6, position: -2.507016728, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
