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
    position: [2.998520989, -1.141129692, -1.426113417, -0.420845275, 1.78737184,
      1.854602032]
goal_constraints:
- joint_constraints:
  - {joint_name: joint_a1, position: 0.52668507, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a2, position: -1.337153275, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a3, position: 0.636306192, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a4, position: -3.38801509, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a5, position: -1.960714446, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
  - {joint_name: joint_a6, position: -2.506108224, tolerance_above: 0.001, tolerance_below: 0.001,
    weight: 1.0}
