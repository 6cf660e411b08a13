# The floor of programs/sim/patrol.pfa (ir-sim, metres): the dock at (1, 1), a post in the
# way to a1, a crate near c8, and a store room at b2 whose walls have no door.
world:
  height: 10
  width: 10
  step_time: 0.1
  sample_time: 0.1
  collision_mode: 'stop'
  control_mode: 'auto'

robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    vel_max: [1.0, 2.0]
    sensors:
      - name: 'lidar2d'
        range_min: 0
        range_max: 2.5
        angle_range: 3.1416
        number: 19
        noise: False

obstacle:
  - shape: {name: 'circle', radius: 0.4}   # the post on the way to a1
    state: [4.5, 1.1, 0]
  - shape: {name: 'rectangle', length: 1.0, width: 1.0}   # the crate on the way to c8
    state: [2.8, 4.0, 0]
  - shape: {name: 'linestring', vertices: [[6.5, 6.5], [9.5, 6.5], [9.5, 9.5], [6.5, 9.5], [6.5, 6.5]]}  # the store room
    state: [0, 0, 0]
