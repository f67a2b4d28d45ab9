# Thesis example 4.8 (docs/cooperative.md §Thesis 4.8): two planar2 arms hold the 0.30 m steel bar
# by ball joints at its ends and turn it by -pi/2 about world x through the pivot
# P = (0, 0.9444908, 0.4351698). Both arms move in the world y-z plane (x = 0); the bases are
# the ones derived in docs/cooperative.md so that the grasp points meet the bar's grasps at the
# thesis's initial joint values. Arm 2 faces arm 1 and needs q2 in [-3pi/2, pi/2].
name: thesis_4_8
description: "Two planar2 arms turn the 0.3 m steel bar by pi/2 about P (thesis 4.8)"
robots:
  - name: arm1
    robot: planar2
    base: {xyz: [0, 0.6560540, 0.0178443], rotation: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}
  - name: arm2
    robot: planar2
    base: {xyz: [0, 1.5253871, -0.1788127], rotation: [[0, 0, -1], [-1, 0, 0], [0, 1, 0]]}
    limits: {j2: {q_min: -4.71238898038469, q_max: 1.5707963267949}}
object:
  name: bar                           # steel, 0.30 m; 4.624 kg; I = M l^2 / 12 about transverse axes
  shapes:
    - {type: rod, from: [-0.15, 0, 0], to: [0.15, 0, 0], diameter: 0.02}
  mass: 4.624
  inertia: {ixx: 0, iyy: 0.03468, izz: 0.03468}
  grasps:
    - {name: p1, xyz: [-0.15, 0, 0]}
    - {name: p2, xyz: [0.15, 0, 0], rotation: [[-1, 0, 0], [0, 1, 0], [0, 0, -1]]}
  carried_by:
    - {robot: arm1, grasp: p1, type: ball}
    - {robot: arm2, grasp: p2, type: ball}
# The thesis's arms and bar are lines in one plane (x = 0): in that idealisation the bar crosses
# arm 1's upper arm at the goal. Real arms sit beside the bar, so bar-arm contacts are allowed
# (the bar is otherwise in the collision checks, at its planned pose).
allowed_collisions:
  - [bar, arm1]
  - [bar, arm2]
task:
  start: {arm1: [0.507766, 1.576467], arm2: [1.430702, -0.794176]}
  object:
    start: {xyz: [0, 1.1447357, 0.4351698], rotation: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}
    goal: {xyz: [0, 0.9444908, 0.2349249], rotation: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
    reference: [-0.2002449, 0, 0]     # P in the bar's frame: the straight path turns about P
    v_max: 0.25
    a_max: 0.5
    w_max: 1.0                        # rad/s, rad/s^2: the limits of thesis 4.4.2
    wd_max: 2.0
  planner: {name: RRTConnect, time_limit: 5, seed: 1, simplify: true}
  time_law: {name: trapezoid, path: point-to-point, sample_rate: 100}
