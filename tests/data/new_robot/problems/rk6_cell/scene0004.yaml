name: ''
robot_model_name: rk6
fixed_frame_transforms:
- child_frame_id: world
  transform:
    translation: [0, 0, 0]
    rotation: [0, 0, 0, 1]
allowed_collision_matrix:
  entry_names: [base_link, link_1, link_2, link_3, link_4, link_5, link_6, spindle,
    floor]
  entry_values:
  - [false, false, false, false, false, false, false, false, true]
  - [false, false, false, true, false, false, false, false, false]
  - [false, false, false, false, false, false, false, false, false]
  - [false, true, false, false, false, false, false, false, false]
  - [false, false, false, false, false, false, false, false, false]
  - [false, false, false, false, false, false, false, true, false]
  - [false, false, false, false, false, false, false, false, false]
  - [false, false, false, false, false, true, false, false, false]
  - [true, false, false, false, false, false, false, false, false]
world:
  collision_objects:
  - id: floor
    primitives:
    - type: box
      dimensions: [4.0, 4.0, 0.05]
    primitive_poses:
    - position: [0.0, 0.0, -0.025]
      orientation: [0.0, 0.0, 0.0, 1.0]
  - id: table
    primitives:
    - type: box
      dimensions: [0.9, 1.4, 0.06]
    primitive_poses:
    - position: [1.5724273716765307, 0.07127561799651402, 0.55]
      orientation: [0.0, 0.0, 0.15381845402060568, 0.9880991262027868]
  - id: pillar
    primitives:
    - type: cylinder
      dimensions: [2.2, 0.12]
    primitive_poses:
    - position: [0.28796506897001783, -1.3395575271734477, 1.1]
      orientation: [0.0, 0.0, 0.0, 1.0]
  - id: pipe
    primitives:
    - type: cylinder
      dimensions: [1.6, 0.06]
    primitive_poses:
    - position: [0.9234603992428281, 1.2, 1.9488408123408298]
      orientation: [0.6772854614785963, 0.20318563844357887, 0.0, 0.7071067811865476]
  - id: fence
    primitives:
    - type: box
      dimensions: [0.05, 3.0, 1.8]
    primitive_poses:
    - position: [-1.5, 0.07844818175489301, 0.9]
      orientation: [0.016991214417852354, 0.03398242883570471, 0.16991214417852352,
        0.9847265389049334]
  - id: fixture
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
    - position: [1.4519641780977708, 0.37082068385472755, 0.6]
      orientation: [0.0, 0.0, -0.33368685206704896, 0.9426839792621827]
robot_state:
  joint_state:
    name: [joint_a1, joint_a2, joint_a3, joint_a4, joint_a5, joint_a6]
    position: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  multi_dof_joint_state:
    joint_names: [virtual_joint]
    transforms:
    - translation: [0.2, -0.1, 0.0]
      rotation: [0.0, 0.0, 0.07492970727274234, 0.9971888181122075]
