name: ''
robot_model_name: rk6_track
fixed_frame_transforms:
- child_frame_id: world
  transform:
    translation: [0, 0, 0]
    rotation: [0, 0, 0, 1]
allowed_collision_matrix:
  entry_names: [track_base, carriage, base_link, link_1, link_2, link_3, link_4, link_5,
    link_6, spindle, floor]
  entry_values:
  - [false, false, false, false, false, false, false, false, false, false, true]
  - [false, false, false, false, false, false, false, false, false, false, true]
  - [false, false, false, false, false, false, false, false, false, false, true]
  - [false, false, false, false, false, true, false, false, false, false, false]
  - [false, false, false, false, false, false, false, false, false, false, false]
  - [false, false, false, true, false, false, false, false, false, false, false]
  - [false, false, false, false, false, false, false, false, false, false, false]
  - [false, false, false, false, false, false, false, false, false, true, false]
  - [false, false, false, false, false, false, false, false, false, false, false]
  - [false, false, false, false, false, false, false, true, false, false, false]
  - [true, true, true, false, false, false, false, false, false, false, false]
world:
  collision_objects:
  - id: floor
    primitives:
    - type: box
      dimensions: [8.0, 5.0, 0.05]
    primitive_poses:
    - position: [1.5, 0.0, -0.025]
      orientation: [0.0, 0.0, 0.0, 1.0]
  - id: conveyor
    primitives:
    - type: box
      dimensions: [4.0, 0.6, 0.7]
    primitive_poses:
    - position: [1.5330461692699633, 1.45, 0.35]
      orientation: [0.0, 0.0, -0.014084969682255097, 0.9999008018943929]
  - id: pillar0
    primitives:
    - type: cylinder
      dimensions: [2.6, 0.15]
    primitive_poses:
    - position: [-0.2, -1.32069257529709, 1.3]
      orientation: [0.0, 0.0, 0.0, 1.0]
  - id: pillar1
    primitives:
    - type: cylinder
      dimensions: [2.6, 0.15]
    primitive_poses:
    - position: [3.2, -1.3369239925524952, 1.3]
      orientation: [0.0, 0.0, 0.0, 1.0]
  - id: gantry
    primitives:
    - type: box
      dimensions: [4.5, 0.2, 0.2]
    primitive_poses:
    - position: [1.5, 0.0, 2.8958236930269963]
      orientation: [0.09983341664682815, 0.0, 0.0, 0.9950041652780258]
  - id: part
    meshes:
    - vertices:
      - [-0.15, -0.15, -0.02]
      - [-0.15, -0.15, 0.02]
      - [-0.15, 0.15, -0.02]
      - [-0.15, 0.15, 0.02]
      - [0.15, -0.15, -0.02]
      - [0.15, -0.15, 0.02]
      - [0.15, 0.15, -0.02]
      - [0.15, 0.15, 0.02]
      - [-0.15, -0.15, 0.020000000000000018]
      - [-0.15, -0.15, 0.32]
      - [-0.15, 0.15, 0.020000000000000018]
      - [-0.15, 0.15, 0.32]
      - [-0.11, -0.15, 0.020000000000000018]
      - [-0.11, -0.15, 0.32]
      - [-0.11, 0.15, 0.020000000000000018]
      - [-0.11, 0.15, 0.32]
      triangles:
      - vertex_indices: [1, 3, 0]
      - vertex_indices: [4, 1, 0]
      - vertex_indices: [0, 3, 2]
      - vertex_indices: [2, 4, 0]
      - vertex_indices: [1, 7, 3]
      - vertex_indices: [5, 1, 4]
      - vertex_indices: [5, 7, 1]
      - vertex_indices: [3, 7, 2]
      - vertex_indices: [6, 4, 2]
      - vertex_indices: [2, 7, 6]
      - vertex_indices: [6, 5, 4]
      - vertex_indices: [7, 5, 6]
      - vertex_indices: [9, 11, 8]
      - vertex_indices: [12, 9, 8]
      - vertex_indices: [8, 11, 10]
      - vertex_indices: [10, 12, 8]
      - vertex_indices: [9, 15, 11]
      - vertex_indices: [13, 9, 12]
      - vertex_indices: [13, 15, 9]
      - vertex_indices: [11, 15, 10]
      - vertex_indices: [14, 12, 10]
      - vertex_indices: [10, 15, 14]
      - vertex_indices: [14, 13, 12]
      - vertex_indices: [15, 13, 14]
    mesh_poses:
    - position: [0.8790606765902371, 1.4, 0.9]
      orientation: [0.0, 0.0, -0.3175817499270945, 0.9482308959917117]
robot_state:
  joint_state:
    name: [track_joint, joint_a1, joint_a2, joint_a3, joint_a4, joint_a5, joint_a6]
    position: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  multi_dof_joint_state:
    joint_names: [virtual_joint]
    transforms:
    - translation: [0.0, 0.0, 0.0]
      rotation: [0, 0, 0, 1]
