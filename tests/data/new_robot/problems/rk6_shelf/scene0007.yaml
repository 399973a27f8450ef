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
  - id: board0
    primitives:
    - type: box
      dimensions: [0.5, 1.6, 0.03]
    primitive_poses:
    - position: [1.7370650069348579, 0.0, 0.4]
      orientation: [0.0, 0.0, -0.08570443455143047, 0.9963206059789287]
  - id: board1
    primitives:
    - type: box
      dimensions: [0.5, 1.6, 0.03]
    primitive_poses:
    - position: [1.7370650069348579, 0.0, 0.95]
      orientation: [0.0, 0.0, -0.08570443455143047, 0.9963206059789287]
  - id: board2
    primitives:
    - type: box
      dimensions: [0.5, 1.6, 0.03]
    primitive_poses:
    - position: [1.7370650069348579, 0.0, 1.5]
      orientation: [0.0, 0.0, -0.08570443455143047, 0.9963206059789287]
  - id: side0
    primitives:
    - type: box
      dimensions: [0.5, 0.03, 1.6]
    primitive_poses:
    - position: [1.6004424562670776, -0.7882475998371513, 0.8]
      orientation: [0.0, 0.0, -0.08570443455143047, 0.9963206059789287]
  - id: side1
    primitives:
    - type: box
      dimensions: [0.5, 0.03, 1.6]
    primitive_poses:
    - position: [1.8736875576026382, 0.7882475998371513, 0.8]
      orientation: [0.0, 0.0, -0.08570443455143047, 0.9963206059789287]
  - id: back
    primitives:
    - type: box
      dimensions: [0.03, 1.6, 1.6]
    primitive_poses:
    - position: [1.9833923818839676, -0.04269454708368131, 0.8]
      orientation: [0.0, 0.0, -0.08570443455143047, 0.9963206059789287]
  - id: box_on_shelf
    primitives:
    - type: box
      dimensions: [0.2, 0.25, 0.18]
    primitive_poses:
    - position: [1.6870650069348578, 0.49111473558103463, 1.05]
      orientation: [0.0, 0.0, 0.19866933079506122, 0.9800665778412416]
  - id: can
    primitives:
    - type: cylinder
      dimensions: [0.25, 0.06]
    primitive_poses:
    - position: [1.6370650069348578, -0.4441785336073649, 0.54]
      orientation: [0.0, 0.0, 0.0, 1.0]
robot_state:
  joint_state:
    name: [joint_a1, joint_a2, joint_a3, joint_a4, joint_a5, joint_a6]
    position: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  multi_dof_joint_state:
    joint_names: [virtual_joint]
    transforms:
    - translation: [0.2, -0.1, 0.0]
      rotation: [0.0, 0.0, 0.07492970727274234, 0.9971888181122075]
