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
    position: [1.658659983, -0.507645403, -2.427489946, 1.690279668, 0.671885122,
      -0.621474453, 0.41303248]
goal_constraints:
- joint_constraints:
  - {joint_name: track_joint, position: 1.02489632, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a1, position: 1.273289694, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a2, position: -0.738089066, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a3, position: -0.009160831, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a4, position: -0.977370638, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a5, position: -0.457683987, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a6, position: 2.702542032, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
