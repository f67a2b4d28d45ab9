// Duration of the TOPP-RA law against the trapezoid law + uniform retiming on planned paths,
// with a payload at the tool (docs/time-laws.md §8, README). Each problem is planned
// once; the same path is then timed by
//   blend  the pipeline's default: trapezoid with parabolic blends (point to point when the
//          blended motion collides), verified, retimed when it fails;
//   p2p    trapezoid point to point (stopping at every waypoint, the path TOPP-RA times),
//          verified, retimed when it fails;
//   topp   TOPP-RA on the polyline (at rest at its corners), verified, retimed only if it failed;
//   toppb  TOPP-RA with corner blends (blend_deviation 0.1 rad; the polyline when the blended
//          motion collides, as plan-and-verify --time-law topp does), verified, retimed only if
//          it failed.
// Every final trajectory is verified in full by coplan's verifier (limits, torques with the
// payload, certified collision check). Output: one TSV row per problem and payload on stdout,
// the median ratios on stderr.
//
// usage: topp_comparison [--payloads 1,3] [--per-family K] [--time-limit S] INPUT...
//   INPUT: a scene file, or a MotionBenchMaker family directory (sceneNNNN.yaml +
//   requestNNNN.yaml pairs, the first K of them), robot panda.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "coplan/geometry/moveit_import.hpp"
#include "coplan/geometry/scene.hpp"
#include "coplan/planner/ompl_planning.hpp"
#include "coplan/planner/pipeline.hpp"
#include "coplan/planner/scene_request.hpp"
#include "coplan/planner/topp.hpp"
#include "coplan/planner/verification.hpp"

namespace fs = std::filesystem;
using namespace coplan;
using namespace coplan::planner;

namespace {

struct Timed {
  double duration = 0.0;
  bool verified = false;
  double retime = 1.0;
  std::string mode;
};

Timed finish(const CollisionModel& model, NewtonEulerDynamics& dyn, const Trajectory& traj, const VerifyOptions& vo,
             const std::string& mode) {
  Timed t;
  t.mode = mode;
  VerificationReport rep = verify(model, &dyn, traj, vo);
  if (rep.verified()) {
    t.duration = traj.duration();
    t.verified = true;
    return t;
  }
  RetimeResult r = retime(model, &dyn, traj, vo);
  t.verified = r.report.verified();
  t.retime = r.scale;
  t.duration = r.trajectory.duration();
  t.mode += std::string("/") + toString(r.status) + (rep.first_violation ? std::string(":") + toString(rep.verdict) : "");
  return t;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> payloads{1.0, 3.0};
  int per_family = 3;
  double time_limit = 2.0;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--payloads" && i + 1 < argc) {
      payloads.clear();
      std::string s = argv[++i];
      for (std::size_t p = 0; p <= s.size();) {
        const std::size_t q = std::min(s.find(',', p), s.size());
        payloads.push_back(std::stod(s.substr(p, q - p)));
        p = q + 1;
      }
    } else if (a == "--per-family" && i + 1 < argc) {
      per_family = std::stoi(argv[++i]);
    } else if (a == "--time-limit" && i + 1 < argc) {
      time_limit = std::stod(argv[++i]);
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "topp_comparison: unknown option " << a << "\n";
      return 2;
    } else {
      inputs.push_back(a);
    }
  }
  struct Problem {
    std::string name;
    Scene scene;
  };
  std::vector<Problem> problems;
  for (const std::string& in : inputs) {
    if (fs::is_directory(in)) {
      for (int k = 1; k <= per_family; ++k) {
        char sc[32], rq[32];
        std::snprintf(sc, sizeof sc, "scene%04d.yaml", k);
        std::snprintf(rq, sizeof rq, "request%04d.yaml", k);
        const fs::path d(in);
        if (!fs::exists(d / sc) || !fs::exists(d / rq)) break;
        try {
          problems.push_back({d.filename().string() + "/" + std::to_string(k),
                              importMoveItScene((d / sc).string(), (d / rq).string(), "panda")});
        } catch (const std::exception& e) {
          std::cerr << "skip " << d / sc << ": " << e.what() << "\n";
        }
      }
    } else {
      problems.push_back({fs::path(in).stem().string(), loadScene(in)});
    }
  }

  std::printf("problem\tpayload_kg\twaypoints\tblend_s\tblend_mode\tp2p_s\tp2p_mode\ttopp_s\ttopp_mode\ttopp_ms"
              "\ttoppb_s\ttoppb_mode\tall_verified\n");
  std::vector<std::vector<double>> r_blend(payloads.size()), r_p2p(payloads.size()), rb_blend(payloads.size()),
      rb_p2p(payloads.size());
  int unverified = 0;
  for (const Problem& p : problems) {
    if (p.scene.cooperative()) {
      std::cerr << "skip " << p.name << ": cooperative scene (TOPP-RA with a shared load is not implemented)\n";
      continue;
    }
    const CollisionModel model(p.scene.collision, p.scene.source);
    PlanRequest req;
    try {
      req = planRequestFromScene(p.scene, model);
    } catch (const std::exception& e) {
      std::cerr << "skip " << p.name << ": " << e.what() << "\n";
      continue;
    }
    req.planning.time_limit = time_limit;
    const PlanResult plan_result = plan(model, req.planning);
    if (plan_result.status != PlanStatus::Solved) {
      std::cerr << "skip " << p.name << ": " << plan_result.message << "\n";
      continue;
    }
    std::vector<VecX> W = plan_result.waypoints;
    if (W.size() == 1) W.push_back(W.front());
    for (std::size_t pi = 0; pi < payloads.size(); ++pi) {
      std::vector<std::optional<planner::Payload>> pl(static_cast<std::size_t>(model.robotCount()));
      // At the tool of the first robot: a compact mass 5 cm beyond it.
      pl[0] = planner::Payload{payloads[pi], Vec3(0.0, 0.0, 0.05), Mat3::Identity() * (payloads[pi] * 4e-4)};
      NewtonEulerDynamics dyn(model, pl, req.g_world);
      TimingRequest tr;
      tr.law = TimeLaw::Trapezoid;
      tr.limits = stackedKinematicLimits(model);
      tr.waypoints = W;
      tr.path = PathMode::Blend;
      const Trajectory blend = parameterize(tr);
      Timed tb;
      {
        const VerificationReport rep = verify(model, &dyn, blend, req.verify);
        if (rep.count(Verdict::Collision) > 0) {
          tr.path = PathMode::PointToPoint;
          tb = finish(model, dyn, parameterize(tr), req.verify, "p2p(blend collides)");
        } else {
          tb = finish(model, dyn, blend, req.verify, "blend");
        }
      }
      tr.path = PathMode::PointToPoint;
      const Timed tp = finish(model, dyn, parameterize(tr), req.verify, "p2p");
      std::vector<RobotModel> robots;
      for (int i = 0; i < dyn.robotCount(); ++i) robots.push_back(dyn.robot(i));
      const auto t0 = std::chrono::steady_clock::now();
      ToppSolver solver(robots, req.g_world);
      const ToppResult& tres = solver.solve(W);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      Timed tt;
      if (tres.status == ToppStatus::Ok) {
        tt = finish(model, dyn, tres.trajectory, req.verify, "topp");
      } else {
        tt.mode = "topp-infeasible";
      }
      Timed tbl;
      {
        ToppOptions ob;
        ob.blend_deviation = 0.1;
        ToppSolver sb(robots, req.g_world, ob);
        const ToppResult& rb = sb.solve(W);
        if (rb.status != ToppStatus::Ok) {
          tbl.mode = "topp-infeasible";
        } else {
          const VerificationReport rep = verify(model, &dyn, rb.trajectory, req.verify);
          if (rep.count(Verdict::Collision) > 0) {
            tbl = tt;
            tbl.mode = "topp(blend collides)";
          } else {
            tbl = finish(model, dyn, rb.trajectory, req.verify, "topp-blend");
          }
        }
      }
      const bool all = tb.verified && tp.verified && tt.verified && tbl.verified;
      unverified += !all;
      std::printf("%s\t%g\t%zu\t%.4f\t%s\t%.4f\t%s\t%.4f\t%s\t%.3f\t%.4f\t%s\t%s\n", p.name.c_str(), payloads[pi],
                  W.size(), tb.duration, tb.mode.c_str(), tp.duration, tp.mode.c_str(), tt.duration, tt.mode.c_str(), ms,
                  tbl.duration, tbl.mode.c_str(), all ? "yes" : "no");
      std::fflush(stdout);
      if (all) {
        r_blend[pi].push_back(tt.duration / tb.duration);
        r_p2p[pi].push_back(tt.duration / tp.duration);
        rb_blend[pi].push_back(tbl.duration / tb.duration);
        rb_p2p[pi].push_back(tbl.duration / tp.duration);
      }
    }
  }
  for (std::size_t pi = 0; pi < payloads.size(); ++pi)
    std::cerr << "payload " << payloads[pi] << " kg: " << r_blend[pi].size()
              << " problems, median duration ratio topp / (trapezoid blend + retiming) = " << median(r_blend[pi])
              << ", topp / (trapezoid point-to-point + retiming) = " << median(r_p2p[pi])
              << "; blended topp / (trapezoid blend + retiming) = " << median(rb_blend[pi])
              << ", blended topp / (trapezoid point-to-point + retiming) = " << median(rb_p2p[pi]) << "\n";
  std::cerr << "rows not verified in all three: " << unverified << "\n";
  return 0;
}
