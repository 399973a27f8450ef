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
    position: [-2.124184749, -0.446220983, -1.474818921, -5.447514149, -0.888208666,
      -2.864776187]
goal_constraints:
- joint_constraints:
  - {joint_name: joint_a1, position: -2.214026459, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a2, position: -2.365520655, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a3, position: -0.006569356, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a4, position: 4.209118776, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a5, position: -1.757537324, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a6, position: -2.131692022, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
