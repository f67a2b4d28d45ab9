#pragma once
// Verification of a timed joint-space trajectory: sampled position, velocity, acceleration and
// torque limits (inverse dynamics passed in, STYLE.md item 8), collision at the samples and
// continuously between them, minimum clearance, and the performance criteria of SPEC table 3.1.
// Retiming finds the smallest uniform time scale that makes a trajectory pass.
// docs/planning.md §Verification states the sampling rule and the guarantees.

#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coplan/geometry/collision.hpp"
#include "coplan/planner/trajectory.hpp"

namespace coplan::planner {

/// Inverse dynamics Γ = ID(q, q̇, q̈) of one robot (its own joints, not the stacked vector).
/// Implementations may keep per-call scratch (not thread safe; one instance per thread).
class InverseDynamics {
 public:
  virtual ~InverseDynamics() = default;
  virtual int robotCount() const = 0;
  virtual void compute(int robot, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
                       const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> tau) = 0;
  /// Called by verify() once per checked state, with the stacked state, before the compute()
  /// calls of that state: a load shared by several robots (a carried object) is set up here.
  virtual void prepare(double /*t*/, const Eigen::Ref<const VecX>& /*q*/, const Eigen::Ref<const VecX>& /*qd*/,
                       const Eigen::Ref<const VecX>& /*qdd*/) {}
  /// Torques of `robot` for several states at once (columns of Q, Qd, Qdd; Tau the same size),
  /// as compute() would give them state by state. Returns false, writing nothing, when this
  /// dynamics cannot (the default, and any dynamics that needs prepare()): verify() then calls
  /// prepare() and compute() state by state. When it returns true, verify() calls neither for
  /// those states.
  virtual bool computeBatch(int /*robot*/, const Eigen::Ref<const MatX>& /*Q*/, const Eigen::Ref<const MatX>& /*Qd*/,
                            const Eigen::Ref<const MatX>& /*Qdd*/, Eigen::Ref<MatX> /*Tau*/) {
    return false;
  }
};

/// Rigid payload held at a robot's grasp point (dynamics::withPayload).
struct Payload {
  double mass = 0.0;                  ///< kg
  Vec3 com_tool = Vec3::Zero();       ///< centre of mass in the grasp (tool) frame, m
  Mat3 inertia_com_tool = Mat3::Zero();  ///< about the centre of mass, tool axes, kg m^2
};

/// Newton-Euler (coplan::dynamics::rnea, SPEC §3) with world gravity, friction and rotor
/// inertia as in the robot files, and an optional payload per robot.
class NewtonEulerDynamics : public InverseDynamics {
 public:
  /// payloads: empty, or one optional per robot.
  explicit NewtonEulerDynamics(const CollisionModel& model,
                               const std::vector<std::optional<Payload>>& payloads = {},
                               const Vec3& g_world = Vec3(0.0, 0.0, -9.81));
  explicit NewtonEulerDynamics(std::vector<RobotModel> robots, const Vec3& g_world = Vec3(0.0, 0.0, -9.81));
  ~NewtonEulerDynamics() override;
  int robotCount() const override;
  void compute(int robot, const Eigen::Ref<const VecX>& q, const Eigen::Ref<const VecX>& qd,
               const Eigen::Ref<const VecX>& qdd, Eigen::Ref<VecX> tau) override;
  /// dynamics::rneaBatch: the states one per SIMD lane.
  bool computeBatch(int robot, const Eigen::Ref<const MatX>& Q, const Eigen::Ref<const MatX>& Qd,
                    const Eigen::Ref<const MatX>& Qdd, Eigen::Ref<MatX> Tau) override;
  /// The robot models actually used (payloads folded in).
  const RobotModel& robot(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Any trajectory: fills q, q̇, q̈ (stacked, size dof) at time t in [0, duration]. verify()
/// samples a block of states before their torques and checks and may sample again out of order
/// (locating a collision), so a sampler must be a pure function of t; what the dynamics needs
/// per state comes through InverseDynamics::prepare.
using TrajectorySampler = std::function<void(double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd)>;

/// Kinds of violation. InconsistentDerivatives: the sampled q̇ disagrees with the motion of q
/// between two checked states by more than a motion within the acceleration limits allows;
/// NotAtRest: q̇ != 0 at the start or the end (VerifyOptions::require_rest); JerkLimit: the jerk
/// exceeds j_max (VerifyOptions::check_jerk).
enum class Verdict {
  Verified,
  PositionLimit,
  VelocityLimit,
  AccelerationLimit,
  TorqueLimit,
  Collision,
  InconsistentDerivatives,
  NotAtRest,
  JerkLimit,
};
const char* toString(Verdict v);
constexpr std::size_t kVerdictCount = 9;

/// Sane range of VerifyOptions::sample_rate and min_check_rate (Hz), and the largest number of
/// checked states and of kept (output) samples one verification may take; beyond them verify()
/// throws std::invalid_argument (the counts are compared as doubles before any conversion).
constexpr double kMinSampleRate = 1.0;
constexpr double kMaxSampleRate = 1e5;
constexpr double kMaxCheckedStates = 2e7;
constexpr double kMaxOutputSamples = 2e6;

struct VerifyOptions {
  /// Output rate, Hz: the kept samples (Samples, trajectory.csv rows) are at t = k/rate and at
  /// the end time. In [kMinSampleRate, kMaxSampleRate].
  double sample_rate = 1000.0;
  /// Limits, torques and collision are checked on a finer grid when needed: the check rate is
  /// sample_rate × m, m the smallest integer making it >= min_check_rate and fine enough that
  /// the motion leaves the joint-space chord between two checked states by at most clearance/10
  /// (docs/planning.md §Verification). So the verdict does not depend on the output rate.
  double min_check_rate = 1000.0;
  /// Extra times (s, within [0, duration]) checked besides the grid, e.g. the rows of a
  /// trajectory file; not kept as output samples.
  std::vector<double> check_times;
  /// Times (s, strictly inside (0, duration)) where a sampler's motion changes piece, such as the
  /// segment ends of a cooperative motion: the velocity is compared 1 ns before and after each
  /// (the finite-difference test of the grid on a 2 ns interval), so a step in it is a velocity
  /// jump (AccelerationLimit of infinite value) however small; with jerk limits the acceleration
  /// too (acceleration_jumps). The Trajectory overload checks its own piece boundaries exactly.
  std::vector<double> boundary_times;
  /// The task is rest to rest: q̇ must be 0 (within tolerance × v_max) at t = 0 and at the end.
  bool require_rest = true;
  /// Absolute resolution of the positions (rad or m) in the consistency test of q against q̇.
  double position_resolution = 1e-9;
  bool check_collision = true;
  /// Continuous check: every chord between consecutive checked states is certified free
  /// (checkMotion, MotionResolution::Certified) with the margin f δ for the chord deviation δ;
  /// the check grid is chosen fine enough that δ <= clearance / 10.
  double clearance = 0.01;       ///< m
  CollisionRequest collision;    ///< level and pair classes of each state check
  /// Exact distance query every `clearance_period` s (0: never): minimum clearance is over
  /// this decimated subset of the samples, not over every sample.
  double clearance_period = 0.01;
  bool check_torque = true;
  /// Check the jerk of every joint that has a jerk limit (JointLimits::j_max > 0); joints without
  /// one are not checked. The jerk is derived from the sampled q̇ and q̈ between consecutive
  /// checked states (h apart): |q̈_b − q̈_a| <= j_max h and |q̇_b − q̇_a − h (q̈_a + q̈_b)/2| <=
  /// j_max h²/4, both true of every motion whose jerk stays within j_max; a q̈ step at a
  /// Trajectory's piece boundary, and q̈ != 0 at a rest end (require_rest), is infinite jerk. Off
  /// by default (the laws other than double-s have acceleration steps); the peak jerk ratio is
  /// reported whenever a joint has a jerk limit.
  bool check_jerk = false;
  double beta = 0.5;             ///< mixed criterion weight, SPEC table 3.1
  /// Relative tolerance on every limit (a law run at its minimum touches k_v and k_a).
  double tolerance = 1e-6;
  bool keep_samples = true;      ///< fill VerificationReport::samples
  void validate() const;         ///< throws std::invalid_argument
};

struct Violation {
  Verdict kind = Verdict::Verified;
  int joint = -1;          ///< stacked joint index (-1 for a collision)
  std::string name;        ///< "robot/joint", or the colliding elements "a - b"
  double time = 0.0;       ///< s
  VecX q;                  ///< stacked configuration at that time
  double value = 0.0;      ///< offending |value| (position: the value itself)
  double limit = 0.0;
};

/// Peak of |x_j| / limit_j over the samples and when it happens.
struct JointPeak {
  double ratio = 0.0;
  double time = 0.0;
};

/// SPEC table 3.1: F = ∫ L dt; trapezoid rule over the samples.
struct Criteria {
  double duration = 0.0;          ///< L = 1, s
  double quadratic_effort = 0.0;  ///< L = Σ_j (Γ_j/Γ_j,max)², s
  double mixed = 0.0;             ///< L = β + (1 − β) Σ_j (Γ_j/Γ_j,max)², s
  double beta = 0.5;
};

/// Samples kept for CSV output: column k is sample k (stacked rows).
struct Samples {
  std::vector<double> t;
  MatX q, qd, qdd, tau;
};

struct VerificationReport {
  Verdict verdict = Verdict::Verified;
  std::optional<Violation> first_violation;  ///< earliest in time
  int violation_count = 0;                   ///< samples (or intervals) with a violation
  std::array<int, kVerdictCount> counts{};   ///< violations per Verdict (index: enum value)
  int velocity_jumps = 0;                    ///< velocity discontinuities (infinite acceleration)
  /// Acceleration discontinuities (infinite jerk) of the joints with a jerk limit: q̈ steps at a
  /// Trajectory's piece boundaries, and q̈ != 0 at a rest end (require_rest). Counted whenever a
  /// joint has j_max, violations only with VerifyOptions::check_jerk.
  int acceleration_jumps = 0;
  std::vector<JointPeak> torque, velocity, acceleration;  ///< per stacked joint
  /// Per stacked joint: |q̈_b − q̈_a| / (h j_max) between checked states, the least peak jerk of
  /// any motion with those accelerations (a q̈ step Δ shows as Δ/(h j_max), so it grows with the
  /// check rate); 0 for joints without j_max. Empty when no joint has a jerk limit.
  std::vector<JointPeak> jerk;
  bool jerk_checked = false;  ///< VerifyOptions::check_jerk was on and some joint has j_max
  double min_clearance = std::numeric_limits<double>::infinity();  ///< m, decimated samples
  double min_clearance_time = 0.0;
  Criteria criteria;
  int sample_count = 0;        ///< kept (output) samples
  long checked_states = 0;     ///< states checked for limits and torques (>= sample_count)
  double check_rate = 0.0;     ///< Hz, the grid of checked states
  double chord_deviation = 0.0;  ///< m, bound on a point's distance from the chord motion (margin added)
  long collision_states = 0;   ///< states checked for collision
  long distance_queries = 0;
  double time = 0.0;           ///< s spent verifying
  Samples samples;

  bool verified() const { return verdict == Verdict::Verified; }
  int count(Verdict v) const { return counts[static_cast<std::size_t>(v)]; }
  double peakTorqueRatio() const;
  double peakVelocityRatio() const;
  double peakAccelerationRatio() const;
  /// Max of `jerk` (0 when empty). The steps counted by acceleration_jumps are not in it.
  double peakJerkRatio() const;
  bool hasJerkLimits() const { return !jerk.empty(); }
};

/// Samples and checks `sampler` on [0, duration]. `model` supplies limits, offsets and
/// collision geometry; `dynamics` (may be null when !options.check_torque) the torques.
/// Between two consecutive checked states (times t_a < t_b, h = t_b − t_a), per joint with
/// A = max(a_max, d_max): |q̇_b − q̇_a| <= A h (else AccelerationLimit, value the finite-
/// difference acceleration) and |q_b − q_a − h (q̇_a + q̇_b)/2| <= A h²/4 (else
/// InconsistentDerivatives): both hold for every motion whose |q̈| stays within A. The jerk
/// likewise one derivative up (VerifyOptions::check_jerk).
/// Throws std::invalid_argument for sizes that disagree with the model, bad options, or more
/// than kMaxCheckedStates / kMaxOutputSamples samples.
VerificationReport verify(const CollisionModel& model, InverseDynamics* dynamics, const TrajectorySampler& sampler,
                          double duration, const VerifyOptions& options = {});
/// A Trajectory is at rest before 0 and after its duration: besides the sampled checks, the
/// velocity is compared just before and just after every piece boundary (and 0 and the end);
/// a jump is an AccelerationLimit violation of infinite value (Violation::value = +inf). With
/// jerk limits the acceleration is compared there too (acceleration_jumps; a JerkLimit violation
/// of infinite value with check_jerk).
VerificationReport verify(const CollisionModel& model, InverseDynamics* dynamics, const Trajectory& trajectory,
                          const VerifyOptions& options = {});

enum class RetimeStatus {
  NotNeeded,     ///< passed at scale 1
  Retimed,       ///< passes at scale s > 1
  Infeasible,    ///< gravity alone (s → ∞) exceeds a torque limit, or no s up to max_scale passes
  NotRetimable,  ///< position limit or collision: time scaling cannot help
};
const char* toString(RetimeStatus s);

struct RetimeOptions {
  double tolerance = 1e-3;  ///< relative width of the final bisection bracket on s
  double max_scale = 1e3;
};

struct RetimeResult {
  RetimeStatus status = RetimeStatus::NotNeeded;
  double scale = 1.0;           ///< smallest passing s found (upper end of the bracket)
  Trajectory trajectory;        ///< trajectory.timeScaled(scale)
  VerificationReport report;    ///< full verification (collision included) of `trajectory`
  /// Infeasible: the joint, time (of the unscaled trajectory) and configuration where the
  /// gravity torque Γ(q, 0, 0) exceeds its limit by the largest ratio, and the torque there.
  std::optional<Violation> gravity_violation;
  double peak_ratio = 0.0;      ///< max over joints of the peak torque/velocity/acceleration ratios
  int iterations = 0;           ///< verifications done during bisection
};

/// Smallest uniform time scale s >= 1 with which `trajectory` passes, by bisection on s:
/// Γ(s) = (A q̈ + C q̇²)/s² + Fv q̇/s + Q + Fs sign(q̇), so the dynamic part shrinks while
/// gravity stays; |q̇|/s and |q̈|/s² shrink exactly. The bisection runs without collision
/// checks (time scaling keeps the path); the final trajectory is verified in full.
RetimeResult retime(const CollisionModel& model, InverseDynamics* dynamics, const Trajectory& trajectory,
                    const VerifyOptions& options = {}, const RetimeOptions& retime_options = {});

}  // namespace coplan::planner
