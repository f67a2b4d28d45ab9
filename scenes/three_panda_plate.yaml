# Three Pandas around a table carry a 3 kg plate (0.3 x 0.3 x 0.03 m, rigid grasps from above,
# 0.12 m from its centre towards each robot) from one side of a 0.16 m block to the other
# (issue 14: more than two redundant carriers). Frames: world z up, the table top at z = 0; the
# bases on a circle of radius 0.65 m at 90, 210 and 330 degrees, each facing the centre. The
# plate moves from x = -0.2 to x = +0.2, its centre 0.15 m above the table; the block between
# makes it rise. Each hand's flange is 0.1 m above the plate's centre plane, z down.
#   coplan plan-and-verify scenes/three_panda_plate.yaml
name: three_panda_plate
description: "Three Pandas carry a 3 kg plate over a block (cooperative planning, three redundant carriers)"
robots:
  - name: a
    robot: panda
    base: {xyz: [0, 0.65, 0], rpy: [0, 0, -1.5707963268]}
  - name: b
    robot: panda
    base: {xyz: [-0.5629165125, -0.325, 0], rpy: [0, 0, 0.5235987756]}
  - name: c
    robot: panda
    base: {xyz: [0.5629165125, -0.325, 0], rpy: [0, 0, 2.6179938780]}
obstacles:
  - name: table
    pose: {xyz: [0, 0, -0.02]}
    shapes:
      - {type: box, size: [1.6, 1.6, 0.04]}
  - name: block                         # 0.16 m high, under the plate's way
    pose: {xyz: [0, -0.02, 0.08]}
    shapes:
      - {type: box, size: [0.04, 0.12, 0.16]}
object:
  name: plate
  shapes:
    - {type: box, size: [0.3, 0.3, 0.03]}
  mass: 3.0
  com: [0, 0, 0]
  inertia: {ixx: 0.022725, iyy: 0.022725, izz: 0.045}   # m (b^2 + c^2) / 12
  grasps:
    - {name: ga, xyz: [0, 0.12, 0.1], rpy: [3.14159265358979, 0, -2.3561944902]}
    - {name: gb, xyz: [-0.1039230485, -0.06, 0.1], rpy: [3.14159265358979, 0, -0.2617993878]}
    - {name: gc, xyz: [0.1039230485, -0.06, 0.1], rpy: [3.14159265358979, 0, 1.8325957146]}
  carried_by:
    - {robot: a, grasp: ga, type: rigid}
    - {robot: b, grasp: gb, type: rigid}
    - {robot: c, grasp: gc, type: rigid}
allowed_collisions:
  - [a/base, table]
  - [b/base, table]
  - [c/base, table]
task:
  # IK of the start grasps in each base frame (coplan ik panda --rpy pi,0,-pi/4)
  start: {a: [-0.3538140088, 0.3148962494, -0.0070304281, -2.1605205849, 0.0035233410, 2.4754065401, 0.4221294000],
          b: [-0.0168939076, -0.1693331516, 0.3143243692, -2.8172146753, 0.1113309854, 2.6534636142, 0.9801994266],
          c: [-0.0125607951, 0.7067043375, 0.1917030547, -1.5183894968, -0.1547929398, 2.2102078630, 1.0122288695]}
  object:
    start: {xyz: [-0.2, 0, 0.15]}
    goal: {xyz: [0.2, 0, 0.15]}
    v_max: 0.25
    a_max: 0.5
    w_max: 1.0
    wd_max: 2.0
  # RRTConnect's range 0.1 (OMPL's default: 0.2 x the space's extent 2.88 = 0.58): the
  # three-arm chain leaves a narrow valid region where long extensions mostly fail (with the
  # default range 15 of 20 seeds planned within 10 s).
  planner: {name: RRTConnect, time_limit: 10, seed: 1, simplify: true, params: {range: 0.1}}
  time_law: {name: trapezoid, path: point-to-point, sample_rate: 1000}
