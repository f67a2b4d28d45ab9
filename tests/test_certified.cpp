// Certified motion checks (MotionResolution::Certified, docs/collision.md): per-body
// displacement bounds against sampled points, thin (2 mm) boards against dense exact
// re-checks, and planners' paths re-checked finely on such a scene.
#include <iostream>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "time_scale.hpp"
#include "coplan/geometry/collision.hpp"
#include "coplan/geometry/scene.hpp"
#include "coplan/planner/ompl_planning.hpp"

namespace coplan {
namespace {

std::string src(const std::string& rel) { return std::string(COPLAN_SOURCE_DIR) + "/" + rel; }

// The bundled Panda (hand, fingers, the 1 kg box it carries) of the default scene, with the
// table and shelf replaced by 2 mm boards around it.
CollisionScene thinBoardScene() {
  CollisionScene s = loadScene(src("scenes/panda_table_shelf.yaml")).collision;
  s.obstacles.clear();
  s.allowed_pairs.clear();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> a(-M_PI, M_PI), r(0.35, 0.7), z(0.1, 0.9);
  for (int i = 0; i < 6; ++i) {
    const double phi = a(rng), rho = r(rng);
    Obstacle o;
    o.name = "board" + std::to_string(i);
    // Vertical board, 2 mm thick, facing the base.
    o.T_world_obstacle = s.robots[0].model.T_world_base *
                         makePose(rotationFromRpy(0, 0, phi), Vec3(rho * std::cos(phi), rho * std::sin(phi), z(rng)));
    o.shapes.push_back(Shape::box(Vec3(0.002, 0.5, 0.5)));
    s.obstacles.push_back(o);
  }
  return s;
}

VecX randomConfiguration(const CollisionModel& model, std::mt19937& rng) {
  const RobotModel& r = model.robot(0);
  VecX q(model.dof());
  for (int j = 0; j < model.dof(); ++j)
    q[j] = std::uniform_real_distribution<double>(r.joints[j].limits.q_min, r.joints[j].limits.q_max)(rng);
  return q;
}

// Dense exact re-check: n + 1 evenly spaced states with the exact cascade, in a workspace of
// its own (so that no separating direction learnt by the certified checks is reused).
bool denseFree(const CollisionModel& model, CollisionWorkspace&, const VecX& qa, const VecX& qb, int n,
               double margin = 0.0) {
  CollisionWorkspace ws(model);
  CollisionRequest req;
  req.margin = margin;
  CollisionResult res;
  for (int i = 0; i <= n; ++i)
    if (checkCollision(model, ws, qa + (static_cast<double>(i) / n) * (qb - qa), req, res)) return false;
  return true;
}

TEST(ElementLeverArms, BoundSampledDisplacementsOfEveryBody) {
  const CollisionModel model(loadScene(src("scenes/panda_table_shelf.yaml")).collision);
  CollisionWorkspace ws(model);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int steps = 200;
  int moving = 0;
  for (int seg = 0; seg < 60; ++seg) {
    const VecX qa = randomConfiguration(model, rng), qb = randomConfiguration(model, rng);
    for (int e = 0; e < model.elementCount(); ++e) {
      const double bound = model.elementDisplacementBound(e, qa, qb);
      EXPECT_LE(bound, model.displacementBound(qa, qb) + 1e-12) << model.elementName(e);
      // Points of the sphere cover: centres and random points inside each sphere.
      std::vector<Vec3> local;
      for (const auto& s : model.elementSpheres(e)) {
        local.push_back(s.center);
        for (int k = 0; k < 4; ++k) {
          Vec3 d(u(rng), u(rng), u(rng));
          local.push_back(s.center + s.radius * d.normalized());
        }
      }
      std::vector<Vec3> prev(local.size());
      std::vector<double> travelled(local.size(), 0.0);
      for (int k = 0; k <= steps; ++k) {
        updateCollisionPoses(model, ws, qa + (static_cast<double>(k) / steps) * (qb - qa));
        for (std::size_t p = 0; p < local.size(); ++p) {
          const Vec3 x = ws.elementPose(e) * local[p];
          if (k > 0) travelled[p] += (x - prev[p]).norm();
          prev[p] = x;
        }
      }
      for (double t : travelled) EXPECT_LE(t, bound + 1e-9) << model.elementName(e);
      if (bound > 0.0) ++moving;
    }
  }
  EXPECT_GT(moving, 0);
  // The base does not move; the distal body's bound is tighter than the all-bodies one.
  const int base = model.findElement("panda/base");
  ASSERT_GE(base, 0);
  for (int k = 0; k < model.dof(); ++k) EXPECT_EQ(model.elementLeverArm(base, k), 0.0);
  const int link2 = model.findElement("panda/link2");
  ASSERT_GE(link2, 0);
  EXPECT_LT(model.elementLeverArm(link2, 0), model.leverArms()[0]);
  EXPECT_EQ(model.elementLeverArm(link2, 3), 0.0);  // joint 4 does not move link 2
}

// The obstacle broadphase (CollisionScene::obstacle_broadphase_from) changes which pairs a
// certified state visits, not the answers: 300 small boxes and spheres around the Panda (plus
// its 2 mm boards), random segments checked with the broadphase on and off, the same verdicts,
// and the accepted ones free at 2 000 exact states.
// thinBoardScene plus 300 small boxes and spheres around the Panda (`rng` draws them).
CollisionScene clutterScene(std::mt19937& rng) {
  CollisionScene scene = thinBoardScene();
  std::uniform_real_distribution<double> xy(-1.2, 1.2), z(0.0, 1.3), size(0.01, 0.06);
  for (int i = 0; i < 300; ++i) {
    Obstacle o;
    o.name = "clutter" + std::to_string(i);
    Vec3 c(xy(rng), xy(rng), z(rng));
    if (c.head<2>().norm() < 0.3) c.x() += 0.6;  // keep the base clear
    o.T_world_obstacle = makePose(rotationFromRpy(xy(rng), xy(rng), xy(rng)), c);
    o.shapes.push_back(i % 2 ? Shape::box(Vec3(size(rng), size(rng), size(rng))) : Shape::sphere(size(rng)));
    scene.obstacles.push_back(o);
  }
  return scene;
}

TEST(CertifiedMotion, ObstacleBroadphaseGivesTheSameVerdicts) {
  std::mt19937 rng(21);
  CollisionScene scene = clutterScene(rng);
  CollisionScene plain_scene = scene;
  plain_scene.obstacle_broadphase_from = 1 << 30;
  const CollisionModel broad(scene), plain(plain_scene);
  CollisionWorkspace wb(broad), wp(plain);
  MotionRequest cert;
  cert.resolution = MotionResolution::Certified;
  MotionResult rb, rp;
  int tried = 0, accepted = 0, rejected = 0, states_broad = 0, states_plain = 0;
  while (tried < 150) {
    const VecX qa = randomConfiguration(broad, rng);
    if (!isCollisionFree(broad, wb, qa)) continue;
    const double scale = std::uniform_real_distribution<double>(0.05, 0.6)(rng);
    const VecX qb = qa + scale * (randomConfiguration(broad, rng) - qa);
    if (!isCollisionFree(broad, wb, qb)) continue;
    ++tried;
    const bool ok_b = checkMotion(broad, wb, qa, qb, cert, rb);
    const bool ok_p = checkMotion(plain, wp, qa, qb, cert, rp);
    EXPECT_EQ(ok_b, ok_p) << "segment " << tried;
    states_broad += rb.states_checked;
    states_plain += rp.states_checked;
    if (ok_b) {
      ++accepted;
      EXPECT_TRUE(denseFree(broad, wb, qa, qb, 2000)) << "accepted a colliding segment (" << tried << ")";
    } else {
      ++rejected;
    }
  }
  std::cout << "  " << accepted << " accepted, " << rejected << " rejected; states " << states_broad
            << " (broadphase) / " << states_plain << " (every pair)\n";
  EXPECT_GT(accepted, 10);
  EXPECT_GT(rejected, 10);
  // The discrete cascade too (it visits the same near obstacles), at margins 0 and 1 cm.
  int colliding = 0;
  for (int i = 0; i < 400; ++i) {
    const VecX q = randomConfiguration(broad, rng);
    for (const double margin : {0.0, 0.01}) {
      CollisionRequest req;
      req.margin = margin;
      req.stop_at_first = false;
      CollisionResult cb, cp;
      const bool hit_b = checkCollision(broad, wb, q, req, cb), hit_p = checkCollision(plain, wp, q, req, cp);
      EXPECT_EQ(hit_b, hit_p) << "state " << i << " margin " << margin;
      EXPECT_EQ(cb.pairs.size(), cp.pairs.size()) << "state " << i << " margin " << margin;
      colliding += hit_b;
    }
  }
  EXPECT_GT(colliding, 50);
}

// With the obstacle broadphase, distance queries visit only the obstacles near enough to beat
// the best distance so far, and chained chords keep one slack per moving element for its
// obstacles (docs/collision.md): the same minimum clearance as with every pair visited, and
// chained polylines still never pass a contact.
TEST(CertifiedMotion, ObstacleBroadphaseKeepsDistancesAndChainsExact) {
  std::mt19937 rng(23);
  const CollisionScene scene = clutterScene(rng);
  CollisionScene plain_scene = scene;
  plain_scene.obstacle_broadphase_from = 1 << 30;
  const CollisionModel broad(scene), plain(plain_scene);
  CollisionWorkspace wb(broad), wp(plain), wd(broad);
  CollisionRequest dist;
  dist.distance = true;
  int compared = 0;
  for (int i = 0; i < 400 && compared < 60; ++i) {
    const VecX q = randomConfiguration(broad, rng);
    CollisionResult cb, cp;
    if (checkCollision(broad, wb, q, dist, cb) || checkCollision(plain, wp, q, dist, cp)) continue;
    ++compared;
    EXPECT_NEAR(cb.clearance, cp.clearance, 1e-9) << "state " << i;
  }
  EXPECT_EQ(compared, 60);

  MotionRequest chained, alone;
  chained.resolution = alone.resolution = MotionResolution::Certified;
  chained.chain = true;
  MotionResult r;
  long states_chained = 0, states_alone = 0, states_plain = 0;
  CollisionWorkspace wpc(plain);
  int accepted = 0, colliding = 0, tried = 0;
  for (int i = 0; i < 2000 && tried < 40; ++i) {
    const VecX qa = randomConfiguration(broad, rng);
    if (!isCollisionFree(broad, wb, qa)) continue;
    const VecX qb = qa + std::uniform_real_distribution<double>(0.1, 0.6)(rng) * (randomConfiguration(broad, rng) - qa);
    ++tried;
    const int chords = 100;
    int first_rejected = chords, first_colliding = chords;
    for (int k = 0; k < chords; ++k) {
      const VecX c0 = qa + (static_cast<double>(k) / chords) * (qb - qa);
      const VecX c1 = qa + (static_cast<double>(k + 1) / chords) * (qb - qa);
      if (first_rejected == chords) {
        if (!checkMotion(broad, wb, c0, c1, chained, r)) first_rejected = k;
        states_chained += r.states_checked;
        checkMotion(broad, wd, c0, c1, alone, r);
        states_alone += r.states_checked;
        checkMotion(plain, wpc, c0, c1, chained, r);
        states_plain += r.states_checked;
      }
      if (first_colliding == chords && !denseFree(broad, wp, c0, c1, 40)) first_colliding = k;
    }
    if (first_rejected == chords) ++accepted;
    if (first_colliding < chords) {
      ++colliding;
      EXPECT_LE(first_rejected, first_colliding) << "a chained chord passed a contact (polyline " << tried << ")";
    }
  }
  EXPECT_GT(accepted, 5);
  EXPECT_GT(colliding, 5);
  // One slack per element for its obstacles is at most kAnchorReach (5 cm) where a pair's own
  // could be larger: chains may break sooner, by a few per cent of the states here (counts, not
  // times). In this clutter most polylines collide, so chaining saves nothing on either model.
  EXPECT_LE(states_chained, 1.25 * static_cast<double>(states_plain));
  std::cout << "[ info ] " << accepted << " polylines accepted, " << colliding << " colliding; states: chained "
            << states_chained << " (every pair: " << states_plain << "), chord by chord " << states_alone << "\n";
}

// A chain's obstacles that were far (more than kAnchorReach, 5 cm) at its anchor are bounded by
// that reach, not by their own distance. The hand swings about joint 1 into a ball that is
// ~25 cm away at the start, with self pairs off (only the environment can end the chain) and 70
// far obstacles that switch the broadphase on: the chain must stop at or before the first
// colliding chord, with the broadphase on and off. (Checked: with an unbounded slack for far
// obstacles the broadphase run passes 3 colliding chords.)
TEST(CertifiedMotion, ChainsStopBeforeObstaclesThatWereFarAtTheAnchor) {
  const Scene full = loadScene(src("scenes/panda_table_shelf.yaml"));
  CollisionScene scene = full.collision;
  scene.obstacles.clear();
  scene.allowed_pairs.clear();
  for (int i = 0; i < 70; ++i) {  // far away: only there to switch the broadphase on
    Obstacle o;
    o.name = "far" + std::to_string(i);
    o.T_world_obstacle = makePose(Mat3::Identity(), Vec3(5.0 + 0.1 * i, 5.0, 0.0));
    o.shapes.push_back(Shape::sphere(0.01));
    scene.obstacles.push_back(o);
  }
  const VecX q0 = full.start();
  VecX q1 = q0;
  q1[0] += 1.0;
  KinematicsWorkspace kws(scene.robots[0].model);
  Obstacle ball;
  ball.name = "ball";
  ball.T_world_obstacle = scene.robots[0].model.T_world_base * toolPose(scene.robots[0].model, kws, q1);
  ball.shapes.push_back(Shape::sphere(0.03));
  scene.obstacles.push_back(ball);
  for (const bool broadphase : {true, false}) {
    CollisionScene sc = scene;
    if (!broadphase) sc.obstacle_broadphase_from = 1 << 30;
    const CollisionModel model(sc);
    CollisionWorkspace ws(model);
    ASSERT_TRUE(isCollisionFree(model, ws, q0));
    MotionRequest chained;
    chained.resolution = MotionResolution::Certified;
    chained.chain = true;
    chained.collision.self = false;  // only the environment can end the chain
    MotionResult r;
    VecX qb = q0;
    qb[0] += 1.6;
    const int chords = 400;
    int first_rejected = chords, first_colliding = chords;
    for (int k = 0; k < chords; ++k) {
      const VecX c0 = q0 + (static_cast<double>(k) / chords) * (qb - q0);
      const VecX c1 = q0 + (static_cast<double>(k + 1) / chords) * (qb - q0);
      if (first_rejected == chords && !checkMotion(model, ws, c0, c1, chained, r)) first_rejected = k;
      if (first_colliding == chords && !denseFree(model, ws, c0, c1, 20)) first_colliding = k;
    }
    ASSERT_LT(first_colliding, chords) << "the swing must reach the ball";
    EXPECT_LE(first_rejected, first_colliding) << (broadphase ? "broadphase" : "every pair");
  }
}

// Random segments against 2 mm boards: every accepted segment is free at 10 000 exact states,
// and (contrapositive, counted) every segment the dense check finds colliding is rejected.
// A one-joint arm (a 5 cm ball 1 m from the axis) sweeping 1 rad past a few small balls: the
// displacement bound (the arc) is nearly attained, so the certified radii are nearly the true
// free intervals, and a pair skipped on a free interval that does not cover a state's whole
// interval lets a colliding segment through. (Skipping when the interval covers the middle half
// of the state's accepts 2 colliding segments of these 20 000.)
CollisionScene ballArmScene(const std::vector<Vec3>& balls) {
  RobotModel m;
  m.name = "arm1";
  Joint j;
  j.name = "j1";
  j.limits = {-4.0, 4.0, 1.0, 1.0, 1.0, 10.0};
  j.inertial = Inertial::slenderRod(1.0, Vec3::Zero(), Vec3(1.0, 0, 0));
  m.joints.push_back(j);
  RobotGeometry g;
  g.bodies.resize(2);
  g.bodies[0].name = "base";
  g.bodies[1].name = "link1";
  g.bodies[1].shapes.push_back(Shape::sphere(0.05, makePose(Mat3::Identity(), Vec3(1.0, 0, 0))));
  CollisionScene s;
  s.robots.push_back(RobotInstance{"arm", m, g});
  for (std::size_t i = 0; i < balls.size(); ++i) {
    Obstacle o;
    o.name = "ball" + std::to_string(i);
    o.T_world_obstacle = makePose(Mat3::Identity(), Vec3(balls[i].x(), balls[i].y(), 0.0));
    o.shapes.push_back(Shape::sphere(balls[i].z()));
    s.obstacles.push_back(o);
  }
  return s;
}

TEST(CertifiedMotion, NearlyTightBoundsNeverPassUnseen) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX qa(1), qb(1), q(1);
  qa << 0.0;
  qb << 1.0;
  MotionRequest req;
  req.resolution = MotionResolution::Certified;
  MotionResult res;
  int tried = 0, accepted = 0, rejected_colliding = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<Vec3> balls;
    const int n = 2 + static_cast<int>(u(rng) * 3);
    for (int k = 0; k < n; ++k) {
      const double th = u(rng), rho = 1.0 + (u(rng) - 0.5) * 0.4, r = 0.005 + u(rng) * 0.045;
      balls.emplace_back(rho * std::cos(th), rho * std::sin(th), r);
    }
    const CollisionModel model(ballArmScene(balls));
    CollisionWorkspace ws(model);
    if (!isCollisionFree(model, ws, qa) || !isCollisionFree(model, ws, qb)) continue;
    ++tried;
    const bool ok = checkMotion(model, ws, qa, qb, req, res);
    bool free = true;
    for (int i = 0; i <= 20000 && free; ++i) {
      q << i / 20000.0;
      free = isCollisionFree(model, ws, q);
    }
    if (ok) {
      ++accepted;
      EXPECT_TRUE(free) << "trial " << trial << ": certified accepted a colliding segment";
    } else if (!free) {
      ++rejected_colliding;
    }
  }
  std::cout << "  " << tried << " segments, " << accepted << " accepted, " << rejected_colliding
            << " rejected and colliding\n";
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(rejected_colliding, 1000);
}

TEST(CertifiedMotion, ThinBoardsNeverPassUnseen) {
  const CollisionModel model(thinBoardScene());
  CollisionWorkspace ws(model);
  std::mt19937 rng(3);
  MotionRequest cert;
  cert.resolution = MotionResolution::Certified;
  MotionRequest ca;
  ca.resolution = MotionResolution::ConservativeAdvancement;
  MotionResult r, rca;
  int accepted = 0, rejected = 0, dense_colliding = 0, tried = 0;
  while (tried < 120) {
    const VecX qa = randomConfiguration(model, rng);
    if (!isCollisionFree(model, ws, qa)) continue;
    // Short to long segments: distal links sweep up to metres.
    const double scale = std::uniform_real_distribution<double>(0.05, 1.0)(rng);
    VecX qb = qa + scale * (randomConfiguration(model, rng) - qa);
    if (!isCollisionFree(model, ws, qb)) continue;
    ++tried;
    const bool ok = checkMotion(model, ws, qa, qb, cert, r);
    const bool dense = denseFree(model, ws, qa, qb, 10000);
    if (!dense) ++dense_colliding;
    if (ok) {
      ++accepted;
      EXPECT_TRUE(dense) << "certified accepted a colliding segment (" << tried << ")";
      EXPECT_DOUBLE_EQ(r.last_valid, 1.0);
    } else {
      ++rejected;
      EXPECT_LT(r.last_valid, 1.0);
    }
    if (!dense) {
      EXPECT_FALSE(ok);
    }
    // Agreement with the exact continuous check: a segment it finds in contact is rejected,
    // and a certified segment passes it.
    checkMotion(model, ws, qa, qb, ca, rca);
    if (!rca.valid && rca.collision.in_collision) {
      EXPECT_FALSE(ok);
    }
    if (ok) {
      EXPECT_TRUE(rca.valid);
    }
  }
  EXPECT_GT(accepted, 10);
  EXPECT_GT(dense_colliding, 10);
  EXPECT_GE(rejected, dense_colliding);
}

TEST(CertifiedMotion, MarginIsKeptAlongAcceptedSegments) {
  const CollisionModel model(thinBoardScene());
  CollisionWorkspace ws(model);
  std::mt19937 rng(8);
  MotionRequest cert;
  cert.resolution = MotionResolution::Certified;
  cert.collision.margin = 0.015;  // below the 2.1 cm link5-link7 gap the real meshes always keep
  MotionResult r;
  int accepted = 0, tried = 0;
  CollisionRequest keep;
  keep.margin = 0.015;
  CollisionResult cr;
  // The real Panda's meshes self-collide in many random configurations: start from states
  // that keep the margin, so that some segments can be accepted at all.
  for (int i = 0; i < 5000 && tried < 60; ++i) {
    const VecX qa = randomConfiguration(model, rng);
    if (checkCollision(model, ws, qa, keep, cr)) continue;
    const VecX qb = qa + 0.3 * (randomConfiguration(model, rng) - qa);
    ++tried;
    if (!checkMotion(model, ws, qa, qb, cert, r)) continue;
    ++accepted;
    EXPECT_TRUE(denseFree(model, ws, qa, qb, 1000, 0.015)) << tried;
  }
  EXPECT_GT(accepted, 5);
}

// Separating directions learnt by certified checks (kept per shape pair in the workspace and
// reused by later certified and discrete checks) never hide a contact: after each certified
// check, the states around its segment are checked with the warm workspace's cascade and with
// the exact level in a fresh workspace, with margins 0 and 1.5 cm; the verdicts must agree
// whenever the exact one is a collision, and the contacts must be many (the test is not vacuous).
TEST(SeparatingDirections, WarmDirectionsNeverHideAContact) {
  for (const bool boards : {false, true}) {
    const CollisionModel model(boards ? thinBoardScene() : loadScene(src("scenes/panda_table_shelf.yaml")).collision);
    CollisionWorkspace warm(model), fresh(model);
    std::mt19937 rng(boards ? 31 : 32);
    std::normal_distribution<double> g(0.0, 0.05);
    MotionRequest cert;
    cert.resolution = MotionResolution::Certified;
    MotionResult mr;
    CollisionResult rw, rf;
    int contacts = 0, free_states = 0;
    for (int seg = 0; seg < 60; ++seg) {
      const VecX qa = randomConfiguration(model, rng);
      const VecX qb = qa + 0.2 * (randomConfiguration(model, rng) - qa);
      checkMotion(model, warm, qa, qb, cert, mr);
      for (int k = 0; k < 10; ++k) {
        VecX q = qa + std::uniform_real_distribution<double>(0.0, 1.0)(rng) * (qb - qa);
        for (int j = 0; j < q.size(); ++j) q[j] += g(rng);
        q = q.cwiseMax(model.robot(0).lowerLimits()).cwiseMin(model.robot(0).upperLimits());
        for (const double margin : {0.0, 0.015}) {
          CollisionRequest cascade, exact;
          cascade.margin = exact.margin = margin;
          exact.level = CheckLevel::Exact;
          const bool hit_exact = checkCollision(model, fresh, q, exact, rf);
          const bool hit_warm = checkCollision(model, warm, q, cascade, rw);
          if (hit_exact) {
            ++contacts;
            EXPECT_TRUE(hit_warm) << "warm directions hid a contact (segment " << seg << ", margin " << margin << ")";
          } else {
            ++free_states;
          }
        }
      }
    }
    EXPECT_GT(contacts, 100);
    EXPECT_GT(free_states, 100);
  }
}

// Chained certified checks (MotionRequest::chain) of polylines cut into 200 short chords (as
// verification's chords between check states): a polyline whose chords are all accepted is
// free at 40 exact states per chord (fresh workspace), every polyline the dense check finds colliding has a rejected chord at or before
// the first colliding one, and chaining needs fewer states than checking each chord alone.
TEST(CertifiedMotion, ChainedChordsNeverPassUnseen) {
  const CollisionModel model(thinBoardScene());
  CollisionWorkspace ws(model), ws_alone(model);
  std::mt19937 rng(41);
  MotionRequest chained, alone;
  chained.resolution = alone.resolution = MotionResolution::Certified;
  chained.chain = true;
  MotionResult r;
  long states_chained = 0, states_alone = 0;
  int accepted = 0, colliding = 0, tried = 0;
  for (int i = 0; i < 2000 && tried < 40; ++i) {
    const VecX qa = randomConfiguration(model, rng);
    if (!isCollisionFree(model, ws, qa)) continue;
    const VecX qb = qa + std::uniform_real_distribution<double>(0.1, 0.6)(rng) * (randomConfiguration(model, rng) - qa);
    ++tried;
    const int chords = 200;
    int first_rejected = chords, first_colliding = chords;
    for (int k = 0; k < chords; ++k) {
      const VecX c0 = qa + (static_cast<double>(k) / chords) * (qb - qa);
      const VecX c1 = qa + (static_cast<double>(k + 1) / chords) * (qb - qa);
      if (first_rejected == chords) {
        if (!checkMotion(model, ws, c0, c1, chained, r)) first_rejected = k;
        states_chained += r.states_checked;
        checkMotion(model, ws_alone, c0, c1, alone, r);
        states_alone += r.states_checked;
      }
      if (first_colliding == chords && !denseFree(model, ws, c0, c1, 40)) first_colliding = k;
    }
    if (first_rejected == chords) ++accepted;
    if (first_colliding < chords) {
      ++colliding;
      EXPECT_LE(first_rejected, first_colliding) << "a chained chord passed a contact (polyline " << tried << ")";
    }
    EXPECT_TRUE(first_rejected < chords || first_colliding == chords);
  }
  EXPECT_GT(accepted, 5);
  EXPECT_GT(colliding, 5);
  EXPECT_LT(states_chained, states_alone);
  std::cout << "[ info ] states: chained " << states_chained << ", chord by chord " << states_alone << "\n";
}

// The last valid state reported for a rejected segment is collision-free and before the board.
TEST(CertifiedMotion, LastValidIsAFreeStateBeforeTheCollision) {
  const CollisionModel model(thinBoardScene());
  CollisionWorkspace ws(model);
  std::mt19937 rng(21);
  MotionRequest cert;
  cert.resolution = MotionResolution::Certified;
  MotionResult r;
  int checked = 0;
  for (int i = 0; i < 400 && checked < 20; ++i) {
    const VecX qa = randomConfiguration(model, rng), qb = randomConfiguration(model, rng);
    if (!isCollisionFree(model, ws, qa) || checkMotion(model, ws, qa, qb, cert, r) || !r.collision.in_collision) continue;
    ++checked;
    const VecX qv = qa + r.last_valid * (qb - qa);
    EXPECT_TRUE(isCollisionFree(model, ws, qv));
    EXPECT_TRUE(denseFree(model, ws, qa, qv, 2000)) << "prefix [0, last_valid] must be free";
  }
  EXPECT_GT(checked, 5);
}

// Several planners on the thin-board scene: returned paths are free under the exact continuous
// check and at 2000 exact states per segment.
TEST(CertifiedPlanning, PlannersReturnFreePathsAmongThinBoards) {
  const CollisionModel model(thinBoardScene());
  CollisionWorkspace ws(model);
  std::mt19937 rng(4);
  VecX start, goal;
  for (int i = 0; i < 1000; ++i) {  // a start and goal the straight segment between does not join
    start = randomConfiguration(model, rng);
    goal = randomConfiguration(model, rng);
    // Start and goal with room around them (2 cm), joined by no straight free segment.
    if (!denseFree(model, ws, start, start, 1, 0.02) || !denseFree(model, ws, goal, goal, 1, 0.02)) continue;
    if (!denseFree(model, ws, start, goal, 2000)) break;
  }
  ASSERT_FALSE(denseFree(model, ws, start, goal, 2000));
  MotionRequest ca;
  ca.resolution = MotionResolution::ConservativeAdvancement;
  ca.min_clearance = 5e-5;
  MotionResult r;
  int solved = 0;
  for (const std::string name : {"RRTConnect", "PRM", "BiTRRT", "LazyPRM", "KPIECE1", "RRTstar"}) {
    planner::PlanningRequest req;
    req.start = start;
    req.goal = goal;
    req.planner = name;
    req.seed = 17;
    req.time_limit = 10.0 * test::timeScale();
    const planner::PlanResult res = planner::plan(model, req);
    // Whether a planner solves this random problem in time is a success rate, not the point
    // here (RRTConnect must; the others are counted); every returned path must be free.
    if (name == "RRTConnect") {
      ASSERT_EQ(res.status, planner::PlanStatus::Solved) << name << ": " << res.message;
    }
    if (res.status != planner::PlanStatus::Solved) {
      std::cout << "[ info ] " << name << ": " << res.message << "\n";
      continue;
    }
    ++solved;
    for (std::size_t i = 1; i < res.waypoints.size(); ++i) {
      EXPECT_TRUE(checkMotion(model, ws, res.waypoints[i - 1], res.waypoints[i], ca, r)) << name << " segment " << i;
      EXPECT_TRUE(denseFree(model, ws, res.waypoints[i - 1], res.waypoints[i], 2000)) << name << " segment " << i;
    }
  }
  EXPECT_GE(solved, 4) << "of 6 planners";
}

}  // namespace
}  // namespace coplan
