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
    position: [1.568875324, -0.228643785, -1.154124034, 1.927589684, 5.270986418,
      1.866417917, 2.837453558]
goal_constraints:
- joint_constraints:
  - {joint_name: track_joint, position: 0.508759434, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a1, position: -0.65921686, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a2, position: -0.650736433, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a3, position: -1.819431784, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a4, position: -1.540745088, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a5, position: 1.742930581, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a6, position: 0.773817735, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
