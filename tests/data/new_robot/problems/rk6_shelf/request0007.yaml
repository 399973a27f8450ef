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
    position: [-0.754371245, -0.946510819, -0.708957796, 4.813405293, 0.160755671,
      0.983394907]
goal_constraints:
- joint_constraints:
  - {joint_name: joint_a1, position: -0.94745603, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a2, position: -0.671731684, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a3, position: -1.385549257, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a4, position: -0.028219924, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a5, position: 1.586398422, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a6, position: -1.678325397, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
