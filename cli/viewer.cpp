// view.html (viewer.hpp).

#include "viewer.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "coplan/geometry/kinematics.hpp"
#include "coplan/geometry/three_export.hpp"
#include "format.hpp"
#include "parse.hpp"

namespace coplan::cli {

extern const char* const kViewTemplate;  // cli/viewer/view.html, embedded at build time

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kThreeModule = "build/three.module.min.js";
constexpr const char* kOrbitControls = "examples/jsm/controls/OrbitControls.js";
constexpr const char* kThreeVersion = "0.170.0";  // scripts/viewer/package.json
constexpr double kFrameRate = 50.0;               // frames per second of the animation, at most

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("--view: cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 | static_cast<unsigned char>(in[i + 1]) << 8 |
                       static_cast<unsigned char>(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

double round6(double x) { return std::round(x * 1e6) / 1e6; }

json matrixJson(const Pose& T) {
  json m = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m.push_back(round6(T.matrix()(r, c)));
  return m;
}

json pointJson(const Vec3& p) { return json::array({round6(p.x()), round6(p.y()), round6(p.z())}); }

}  // namespace

std::string threeDir() {
  std::vector<std::string> places;
  if (const char* env = std::getenv("COPLAN_THREE_DIR"); env && *env) {
    places.push_back(env);
  } else {
#ifdef COPLAN_THREE_SOURCE_DIR
    places.push_back(COPLAN_THREE_SOURCE_DIR);
#endif
#ifdef COPLAN_THREE_INSTALL_DIR
    places.push_back(COPLAN_THREE_INSTALL_DIR);
#endif
  }
  std::error_code ec;
  for (const std::string& d : places)
    if (fs::is_regular_file(d + "/" + kThreeModule, ec) && fs::is_regular_file(d + "/" + kOrbitControls, ec)) return d;
  std::string list;
  for (const std::string& d : places) list += (list.empty() ? "" : ", ") + d;
  throw UsageError(std::string("--view: three.js ") + kThreeVersion + " not found (looked for " + kThreeModule + " and " +
                   kOrbitControls + " in " + (list.empty() ? "no directory" : list) +
                   "); run scripts/install-deps.sh (npm package 'three' into scripts/viewer/node_modules), or set "
                   "COPLAN_THREE_DIR to the directory of an npm 'three' " + kThreeVersion + " package");
}

ViewText viewText(const Scene& scene, const CollisionModel& model, const std::string& planner,
                  const planner::VerificationReport& report, double duration, double retime_factor) {
  ViewText v;
  v.title = scene.name.empty() ? scene.source : scene.name + " (" + scene.source + ")";
  std::string robots;
  for (int i = 0; i < model.robotCount(); ++i)
    robots += (i ? ", " : "") + model.robotName(i) + " (" + model.robot(i).name + ", " +
              std::to_string(model.robot(i).dof()) + " joints)";
  v.info.push_back("robots: " + robots);
  if (!planner.empty()) v.info.push_back("planner: " + planner);
  v.info.push_back("duration " + formatShort(duration, 4) + " s, retime factor " + formatShort(retime_factor, 4) +
                   ", peak torque ratio " + formatShort(report.peakTorqueRatio(), 3));
  v.verdict = planner::toString(report.verdict);
  return v;
}

std::string viewHtml(const Scene& scene, const CollisionModel& model, const planner::Samples& s,
                     const planner::VerificationReport* report, const ViewText& text, const std::string& three_dir) {
  if (s.t.empty()) throw std::invalid_argument("viewHtml: no samples");
  // Three.js version check: a different one may work, but the page was written against this one.
  try {
    const json pkg = json::parse(readText(three_dir + "/package.json"));
    if (pkg.value("version", "") != kThreeVersion)
      std::cerr << "coplan: warning: --view: " << three_dir << " holds three " << pkg.value("version", "?")
                << ", the viewer is written for " << kThreeVersion << "\n";
  } catch (const std::exception&) {
    std::cerr << "coplan: warning: --view: cannot read " << three_dir << "/package.json (three.js version unknown)\n";
  }
  json d;
  d["title"] = text.title;
  d["info"] = text.info;
  d["verdict"] = text.verdict.empty() ? json(nullptr) : json(text.verdict);
  json robots = json::array();
  for (int i = 0; i < model.robotCount(); ++i) {
    json joints = json::array();
    for (const Joint& j : model.robot(i).joints)
      joints.push_back({{"name", j.name}, {"unit", j.type == JointType::Prismatic ? "m" : "rad"}});
    robots.push_back({{"name", model.robotName(i)}, {"joints", joints}});
  }
  d["robots"] = robots;

  // Frames: every m-th sample (at most kFrameRate per second) and the last one.
  std::vector<std::size_t> frames;
  const std::size_t n = s.t.size();
  const double span = s.t.back() - s.t.front();
  const double rate = n > 1 && span > 0 ? static_cast<double>(n - 1) / span : kFrameRate;
  const std::size_t step = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(rate / kFrameRate)));
  for (std::size_t k = 0; k < n; k += step) frames.push_back(k);
  if (frames.back() != n - 1) frames.push_back(n - 1);

  CollisionWorkspace ws(model);
  std::vector<int> moving;
  json fixed = json::object();
  updateCollisionPoses(model, ws, s.q.col(0));
  for (int id = 0; id < model.elementCount(); ++id) {
    // Robot bodies and the carried object move; obstacles do not.
    bool moves = false;
    for (int k = 0; k < model.dof() && !moves; ++k) moves = model.elementLeverArm(id, k) > 0.0;
    const std::string& name = model.elementName(id);
    for (int i = 0; i < model.robotCount() && !moves; ++i) moves = name.rfind(model.robotName(i) + "/", 0) == 0;
    if (moves || (scene.collision.object && name == scene.collision.object->name))
      moving.push_back(id);
    else
      fixed[std::to_string(id)] = matrixJson(ws.elementPose(id));
  }
  std::vector<KinematicsWorkspace> kws;
  for (int i = 0; i < model.robotCount(); ++i) kws.emplace_back(model.robot(i));
  const bool torques = s.tau.rows() == model.dof() && s.tau.cols() == static_cast<Eigen::Index>(n);
  json jt = json::array(), jq = json::array(), jr = json::array(), jp = json::array(), jg = json::array();
  for (const std::size_t k : frames) {
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    jt.push_back(s.t[k]);
    json q = json::array(), r = json::array(), p = json::array(), g = json::array();
    for (int i = 0; i < model.dof(); ++i) q.push_back(round6(s.q(i, c)));
    if (torques)
      for (int i = 0; i < model.robotCount(); ++i)
        for (int j = 0; j < model.robot(i).dof(); ++j) {
          const double lim = model.robot(i).joints[static_cast<std::size_t>(j)].limits.effort_max;
          const double tau = s.tau(model.robotOffset(i) + j, c);
          r.push_back(lim > 0 ? round6(std::abs(tau) / lim) : 0.0);
        }
    updateCollisionPoses(model, ws, s.q.col(c));
    for (const int id : moving)
      for (const auto& v : matrixJson(ws.elementPose(id))) p.push_back(v);
    for (int i = 0; i < model.robotCount(); ++i) {
      const VecX qi = s.q.col(c).segment(model.robotOffset(i), model.robot(i).dof());
      for (const auto& v : pointJson(toolPose(model.robot(i), kws[static_cast<std::size_t>(i)], qi).translation()))
        g.push_back(v);
    }
    jq.push_back(q);
    if (torques) jr.push_back(r);
    jp.push_back(p);
    jg.push_back(g);
  }
  d["fixed"] = fixed;
  d["frames"] = {{"t", jt}, {"q", jq}, {"ratio", torques ? jr : json(nullptr)}, {"moving", moving},
                 {"poses", jp}, {"grasp", jg}};

  // Markers: the first violation (where the grasp points were then; the closest points when
  // it is a collision) and the minimum clearance (closest points of the closest pair).
  json markers = json::array();
  auto sampleAt = [&](double t) {
    const auto it = std::lower_bound(s.t.begin(), s.t.end(), t);
    std::size_t k = static_cast<std::size_t>(it - s.t.begin());
    if (k >= n) k = n - 1;
    if (k > 0 && std::abs(s.t[k - 1] - t) < std::abs(s.t[k] - t)) --k;
    return k;
  };
  auto closest = [&](const VecX& q, CollisionResult& res) {
    CollisionRequest req;
    req.distance = true;
    req.stop_at_first = true;
    checkCollision(model, ws, q, req, res);
  };
  if (report && report->first_violation) {
    const planner::Violation& v = *report->first_violation;
    const VecX q = v.q.size() == model.dof() ? v.q : VecX(s.q.col(static_cast<Eigen::Index>(sampleAt(v.time))));
    json pts = json::array();
    if (v.kind == planner::Verdict::Collision) {
      CollisionResult res;
      closest(q, res);
      pts.push_back(pointJson(res.p_world_a));
    } else {  // the grasp point of the robot whose joint it is (of every robot: no joint)
      for (int i = 0; i < model.robotCount(); ++i)
        if (v.joint < 0 || (v.joint >= model.robotOffset(i) && v.joint < model.robotOffset(i) + model.robot(i).dof()))
          pts.push_back(pointJson(toolPose(model.robot(i), kws[static_cast<std::size_t>(i)],
                                         q.segment(model.robotOffset(i), model.robot(i).dof()))
                                    .translation()));
    }
    std::string label = "first violation: " + std::string(planner::toString(v.kind)) + " " + v.name + " at t = " +
                        formatShort(v.time, 4) + " s";
    if (std::isfinite(v.value) && std::isfinite(v.limit) && v.kind != planner::Verdict::Collision)
      label += " (" + formatShort(v.value, 4) + " > " + formatShort(v.limit, 4) + ")";
    markers.push_back({{"kind", "violation"}, {"t", v.time}, {"label", label}, {"points", pts}});
  }
  if (report && std::isfinite(report->min_clearance)) {
    const std::size_t k = sampleAt(report->min_clearance_time);
    CollisionResult res;
    closest(s.q.col(static_cast<Eigen::Index>(k)), res);
    json pts = json::array();
    std::string pair;
    if (std::isfinite(res.clearance) && res.closest.a >= 0 && res.closest.b >= 0) {
      pts.push_back(pointJson(res.p_world_a));
      pts.push_back(pointJson(res.p_world_b));
      pair = " between " + model.elementName(res.closest.a) + " and " + model.elementName(res.closest.b);
    }
    markers.push_back({{"kind", "clearance"},
                       {"t", s.t[k]},
                       {"label", "minimum clearance " + formatShort(report->min_clearance * 1000, 4) + " mm" + pair +
                                     " at t = " + formatShort(s.t[k], 4) + " s"},
                       {"points", pts}});
  }
  d["markers"] = markers;

  std::string data = d.dump(-1, ' ', false, json::error_handler_t::replace);
  data.pop_back();  // '}': the scene's geometry goes in as written by the geometry layer
  data += ",\"scene\":" + threeSceneJson(scene.collision, model) + "}";

  const std::string three = readText(three_dir + "/" + kThreeModule);
  const std::string orbit = readText(three_dir + "/" + kOrbitControls);
  const json importmap = {{"imports",
                           {{"three", "data:text/javascript;base64," + base64(three)},
                            {"three/addons/controls/OrbitControls.js", "data:text/javascript;base64," + base64(orbit)}}}};
  std::string html = kViewTemplate;
  const std::string pm = "@COPLAN_IMPORTMAP@", pd = "@COPLAN_DATA@";
  const std::size_t im = html.find(pm);
  const std::size_t id = html.find(pd);
  if (im == std::string::npos || id == std::string::npos || id < im)
    throw std::logic_error("viewHtml: the page template lacks its placeholders");
  return html.substr(0, im) + importmap.dump() + html.substr(im + pm.size(), id - im - pm.size()) +
         htmlSafeJson(data) + html.substr(id + pd.size());
}

}  // namespace coplan::cli
