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
    - position: [1.7230442265829402, 0.0, 0.4]
      orientation: [0.0, 0.0, 0.06531422740722864, 0.9978647461946919]
  - id: board1
    primitives:
    - type: box
      dimensions: [0.5, 1.6, 0.03]
    primitive_poses:
    - position: [1.7230442265829402, 0.0, 0.95]
      orientation: [0.0, 0.0, 0.06531422740722864, 0.9978647461946919]
  - id: board2
    primitives:
    - type: box
      dimensions: [0.5, 1.6, 0.03]
    primitive_poses:
    - position: [1.7230442265829402, 0.0, 1.5]
      orientation: [0.0, 0.0, 0.06531422740722864, 0.9978647461946919]
  - id: side0
    primitives:
    - type: box
      dimensions: [0.5, 0.03, 1.6]
    primitive_poses:
    - position: [1.8273238505103269, -0.793174482717115, 0.8]
      orientation: [0.0, 0.0, 0.06531422740722864, 0.9978647461946919]
  - id: side1
    primitives:
    - type: box
      dimensions: [0.5, 0.03, 1.6]
    primitive_poses:
    - position: [1.6187646026555536, 0.793174482717115, 0.8]
      orientation: [0.0, 0.0, 0.06531422740722864, 0.9978647461946919]
  - id: back
    primitives:
    - type: box
      dimensions: [0.03, 1.6, 1.6]
    primitive_poses:
    - position: [1.9709112524320387, 0.032587382477308295, 0.8]
      orientation: [0.0, 0.0, 0.06531422740722864, 0.9978647461946919]
  - id: box_on_shelf
    primitives:
    - type: box
      dimensions: [0.2, 0.25, 0.18]
    primitive_poses:
    - position: [1.6730442265829402, 0.2742096246178902, 1.05]
      orientation: [0.0, 0.0, 0.19866933079506122, 0.9800665778412416]
  - id: can
    primitives:
    - type: cylinder
      dimensions: [0.25, 0.06]
    primitive_poses:
    - position: [1.6230442265829401, -0.3954385198575711, 0.54]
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
