#pragma once
// Time parameterisation of joint-space paths: synchronised point-to-point segments and
// linear segments with parabolic blends through via points (SPEC §5, thesis 3.6.2.2).
// docs/time-laws.md states the synchronisation rule and the blend deviation bound.

#include <Eigen/Core>
#include <vector>

#include "coplan/geometry/transform.hpp"
#include "coplan/planner/time_law.hpp"

namespace coplan::planner {

/// How the joints of one point-to-point segment share its duration.
enum class SyncMode {
  /// All joints follow one normalised profile s(t) ∈ [0, 1]: q(t) = q_i + s(t) (q_f − q_i), so
  /// the motion stays on the joint-space straight segment the planner checked, and every joint's
  /// profile is a scaled copy (same phase times, reduced speed). T is the minimum duration of the
  /// law for a unit displacement under k_v' = min_j k_v,j/|D_j|, k_a' = min_j k_a,j/|D_j|,
  /// k_d' = min_j k_d,j/|D_j|. For the polynomial laws this is exactly max_j T_min,j; for the
  /// trapezoid and actuator laws it can be longer when the joints' own phase times disagree.
  Straight,
  /// T = max_j T_min,j; each joint runs its own law stretched to T (reduced cruise speed for the
  /// trapezoid and actuator laws). The slowest joint is at its minimum, but for those two laws
  /// the joint-space path leaves the straight segment.
  Independent,
};
const char* toString(SyncMode mode);

/// How a path of several waypoints is timed.
enum class PathMode {
  /// Stop at every waypoint: one synchronised rest-to-rest segment per pair of waypoints.
  PointToPoint,
  /// Linear segments with parabolic blends (LSPB with via points): constant velocity along each
  /// straight segment, constant acceleration in a blend centred on each via point. Velocity is
  /// continuous; the path passes near the via points, within |v_k − v_{k−1}| b_k / 8 per joint
  /// (Trajectory::viaDeviation). Uses the trapezoid or actuator law only (blend acceleration
  /// limit k_a, or min(k_a, k_d) for the actuator law). SyncMode does not apply: the straight
  /// stretches are shared by all joints by construction.
  Blend,
};
const char* toString(PathMode mode);

/// Ruckig-like input: everything needed to time a joint-space path.
struct TimingRequest {
  TimeLaw law = TimeLaw::Trapezoid;
  SyncMode sync = SyncMode::Straight;
  PathMode path = PathMode::PointToPoint;
  std::vector<KinematicLimits> limits;  ///< one per joint
  std::vector<VecX> waypoints;          ///< >= 2, each of size limits.size()

  /// Throws std::invalid_argument naming the joint, the limit or the waypoint at fault.
  void validate() const;
};

/// A timed joint-space trajectory, sampled by evaluate(). Rest before 0 and after duration().
/// A value type; evaluation allocates nothing and is safe from several threads.
class Trajectory {
 public:
  Trajectory() = default;

  int dof() const { return n_; }
  /// Including the time scale.
  double duration() const { return scale_ * T_; }
  /// Position, velocity, acceleration of every joint at time t (s); outputs must have size dof()
  /// (throws std::invalid_argument otherwise). No allocation.
  void evaluate(double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) const;
  /// The limit from the left at t: the piece ending at t (rest at q(0) for t <= 0). Differs
  /// from evaluate(t) only where a law's velocity or acceleration jumps (piece boundaries).
  void evaluateBefore(double t, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd, Eigen::Ref<VecX> qdd) const;
  /// Convenience wrappers (allocate the result).
  VecX position(double t) const;
  VecX velocity(double t) const;
  VecX acceleration(double t) const;

  /// The same path run s times slower: q_s(t) = q(t/s), qd_s = qd/s, qdd_s = qdd/s²,
  /// duration × s. s > 0 (s < 1 speeds up and may break the limits). Composes multiplicatively.
  Trajectory timeScaled(double s) const;
  double timeScale() const { return scale_; }

  /// Number of waypoints and the time at which the trajectory is at (point to point) or closest
  /// in time to (blend: centre of the blend) each waypoint, time scale included.
  int waypointCount() const { return static_cast<int>(waypoint_times_.size()); }
  double waypointTime(int k) const { return scale_ * waypoint_times_[static_cast<std::size_t>(k)]; }
  /// Per joint, how far the trajectory passes from waypoint k: q(waypointTime(k)) − w_k =
  /// (v_k − v_{k−1}) b_k / 8 for a blend, 0 when stopping there. Unchanged by time scaling.
  const VecX& viaDeviation(int k) const { return deviation_[static_cast<std::size_t>(k)]; }
  /// Number of internal pieces (segments, blends, linear stretches) and their start times.
  int pieceCount() const { return static_cast<int>(pieces_.size()); }
  double pieceStart(int k) const { return scale_ * pieces_[static_cast<std::size_t>(k)].t0; }

  /// Builder of path-following trajectories (the TOPP-RA law, topp.hpp): beginPieces clears
  /// this trajectory (time scale 1, storage kept, so rebuilding one of similar size does not
  /// allocate), the append calls add pieces in time order, endPieces closes it.
  void beginPieces(int dof, const Eigen::Ref<const VecX>& q_start);
  /// Constant acceleration from (q0, v0) to (q1, v1) in dur > 0 s; consistent knots
  /// (q1 − q0 = (v0 + v1) dur / 2) are evaluated from the nearer end, so both ends are exact.
  void appendQuadraticPiece(double dur, const Eigen::Ref<const VecX>& q0, const Eigen::Ref<const VecX>& v0,
                            const Eigen::Ref<const VecX>& q1, const Eigen::Ref<const VecX>& v1);
  /// A corner blend followed at constant path acceleration: the path is the quadratic Bézier
  /// q(σ) = P + ℓ (σ² d_out − (1 − σ)² d_in), σ = s/(2ℓ) ∈ [0, 1] (tangent to the lines of unit
  /// directions d_in and d_out at its ends, q'(s) = (1 − σ) d_in + σ d_out, q'' = (d_out −
  /// d_in)/(2ℓ)), and the path parameter goes from s0 at speed sd0 to s1 at speed sd1 in dur s.
  void appendBlendPiece(double dur, const Eigen::Ref<const VecX>& P, const Eigen::Ref<const VecX>& d_in,
                        const Eigen::Ref<const VecX>& d_out, double ell, double s0, double sd0, double s1, double sd1);
  /// waypoint_times: the time at (or, at a blend, nearest to) each waypoint; deviation: the
  /// per-joint offset from each waypoint there (one column per waypoint).
  void endPieces(const Eigen::Ref<const VecX>& q_end, const std::vector<double>& waypoint_times,
                 const Eigen::Ref<const MatX>& deviation);

 private:
  friend Trajectory parameterize(const TimingRequest& request);

  struct Piece {
    double t0 = 0.0, dur = 0.0;  // unscaled start and duration
    bool quadratic = false;      // false: JointProfile per joint; true: constant acceleration
    bool blend = false;          // a Bézier corner blend (appendBlendPiece), offset into blends_
    std::size_t offset = 0;      // into profiles_, quads_ or blends_, n_ entries
    double ell = 0.0, s0 = 0.0, sd0 = 0.0, s1 = 0.0, sd1 = 0.0;  // blend only
  };
  struct BlendJoint {
    double P = 0.0, d_in = 0.0, d_out = 0.0;
  };
  // q(τ) = q0 + v0 τ + ½ a τ² for τ <= dur/2, q1 − v1 (dur − τ) + ½ a (dur − τ)² after, so
  // both ends are exact.
  struct Quad {
    double q0 = 0.0, v0 = 0.0, q1 = 0.0, v1 = 0.0, a = 0.0;
  };

  void evaluateUnscaled(double tau, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd,
                        Eigen::Ref<VecX> qdd) const;
  void evaluatePiece(const Piece& p, double s, Eigen::Ref<VecX> q, Eigen::Ref<VecX> qd,
                     Eigen::Ref<VecX> qdd) const;

  int n_ = 0;
  double T_ = 0.0, scale_ = 1.0;
  VecX q_start_, q_end_;
  std::vector<Piece> pieces_;
  std::vector<double> starts_;  // pieces_[k].t0, for the binary search
  std::vector<JointProfile> profiles_;
  std::vector<Quad> quads_;
  std::vector<BlendJoint> blends_;
  std::vector<double> waypoint_times_;
  std::vector<VecX> deviation_;
};

/// Times `request.waypoints` (validates the request first).
Trajectory parameterize(const TimingRequest& request);

/// One synchronised rest-to-rest segment from q_i to q_f.
Trajectory pointToPoint(const VecX& q_i, const VecX& q_f, const std::vector<KinematicLimits>& limits,
                        TimeLaw law = TimeLaw::Trapezoid, SyncMode sync = SyncMode::Straight);

/// Minimum common duration of a synchronised segment of displacement D (per joint).
double synchronisedDuration(TimeLaw law, const VecX& D, const std::vector<KinematicLimits>& limits,
                            SyncMode sync = SyncMode::Straight);

}  // namespace coplan::planner
