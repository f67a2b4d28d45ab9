# Two Pandas facing each other across a table carry a 2 kg box (0.1 x 0.4 x 0.1 m, held from
# above near its ends, rigid grasps) from one side of a low wall to the other (issue 14).
# Frames: world z up, the table top at z = 0; the Pandas' bases 1.1 m apart on the table, the
# left one at y = -0.55 facing +y, the right one at y = +0.55 facing -y. The box starts at
# x = -0.3 and ends at x = +0.3, its centre 0.15 m above the table; the wall between (x = 0,
# 0.2 m high) makes it rise over. Each hand's flange is 0.1 m above the box centre, z down, its
# fingers (open) astride the box's 0.1 m width. Plan, split the load and verify the torques:
#   coplan plan-and-verify scenes/two_panda_box.yaml
name: two_panda_box
description: "Two Pandas carry a 2 kg box over a wall (cooperative planning, redundant carriers, issue 14)"
robots:
  - name: left
    robot: panda
    base: {xyz: [0, -0.55, 0], rpy: [0, 0, 1.5707963267949]}
  - name: right
    robot: panda
    base: {xyz: [0, 0.55, 0], rpy: [0, 0, -1.5707963267949]}
obstacles:
  - name: table                         # top surface at z = 0, both robots stand on it
    pose: {xyz: [0, 0, -0.02]}
    shapes:
      - {type: box, size: [1.2, 1.6, 0.04]}
  - name: wall                          # 4 cm thick, 0.5 m long, 0.2 m high, across the box's way
    pose: {xyz: [0, 0, 0.1]}
    shapes:
      - {type: box, size: [0.04, 0.5, 0.2]}
object:
  name: box                             # 2 kg, centre of gravity at its centre
  shapes:
    - {type: box, size: [0.1, 0.4, 0.1]}
  mass: 2.0
  com: [0, 0, 0]
  inertia: {ixx: 0.028333, iyy: 0.003333, izz: 0.028333}   # m (b^2 + c^2) / 12
  grasps:
    - {name: left_end, xyz: [0, -0.15, 0.1], rpy: [3.14159265358979, 0, 0.785398163397448]}
    - {name: right_end, xyz: [0, 0.15, 0.1], rpy: [3.14159265358979, 0, -2.35619449019234]}
  carried_by:
    - {robot: left, grasp: left_end, type: rigid}
    - {robot: right, grasp: right_end, type: rigid}
allowed_collisions:
  - [left/base, table]
  - [right/base, table]
task:
  # IK of the start grasps (coplan ik panda --position 0.4,+-0.3,0.25 --rpy pi,0,-pi/4 in each base frame)
  start: {left: [0.2327193595, 0.1734539973, 0.4015784074, -2.397369391, -0.1219595153, 2.553832739, 1.515932528],
          right: [-0.2328321586, 0.1734455197, -0.401468344, -2.397370237, 0.1219222705, 2.553835198, 0.05489034883]}
  object:
    start: {xyz: [-0.3, 0, 0.15]}
    goal: {xyz: [0.3, 0, 0.15]}
    v_max: 0.25
    a_max: 0.5
    w_max: 1.0
    wd_max: 2.0
  planner: {name: RRTConnect, time_limit: 10, seed: 1, simplify: true}
  time_law: {name: trapezoid, path: point-to-point, sample_rate: 1000}
