// SPDX-License-Identifier: MIT
// sora::sim — motion generators with exact (or finely integrated) truth.
//
// Every generator gives, as a function of the time tau_s since it started,
//   * the body-frame angular rate omega(tau) in rad/s (what a gyro measures),
//   * the relative attitude r(tau), body -> reference, Hamilton, scalar first,
//     with r(0) = identity, satisfying the kinematics q' = 1/2 q (x) (0, omega)
//     (sora/conventions.hpp, items 1, 2, 4).
// A generator started at attitude q_start has truth q(tau) = q_start (x) r(tau):
// a constant left factor changes the reference frame only, never the body
// rate. That is how segments are chained with a continuous attitude.
//
// Generators:
//   ConstantRate  r(tau) = exp(omega tau / 2)                        (exact)
//   Coning        classical coning, closed form below                 (exact)
//   SmoothRandom  per-axis sums of seeded sinusoids; r(tau) from a
//                 4th-order Magnus integration in double              (~1e-11 rad)
// and a Scenario: segments of these (plus rest) back to back, streamed by
// MotionStream as gyro samples at t_k = k dt with the truth at t_{k+1}.
//
// Everything here is double precision, heap-free, free of host I/O, and uses
// sora::sqrt / sora::sincos (not <cmath>), so a stream is bit-identical on
// every platform for a given seed, provided the compiler does not contract
// a*b+c into fused multiply-adds (host_sim's sources are built with
// -ffp-contract=off; x86-64 without -mfma never contracts).
#pragma once

#include <array>
#include <cstdint>

#include "sora/quat.hpp"
#include "sora/sim/exp_map.hpp"
#include "sora/sim/prng.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora::sim {

using Vec3d = Vec3<double>;
using Quatd = Quat<double>;

inline constexpr double deg_to_rad = Constants<double>::pi / 180.0;

// ---------------------------------------------------------------------------
// Generators
// ---------------------------------------------------------------------------

/// Constant body rate: r(tau) = exp(omega tau / 2), a rotation by |omega| tau
/// about omega/|omega|. Exact (exp_rotation_vector: a few ulps; tau |omega|
/// up to ~10^6 rad).
struct ConstantRate {
  Vec3d rate_rad_s{};

  constexpr Vec3d rate_at(double /*tau_s*/) const { return rate_rad_s; }
  constexpr Quatd attitude_at(double tau_s) const {
    return exp_rotation_vector(tau_s * rate_rad_s);
  }
};

/// Classical coning of half-angle alpha at coning rate Omega (rad/s, signed).
///
/// Cone attitude: a rotation by alpha about the axis u(t) = (0, cos Wt, sin Wt),
/// which turns in the y-z plane at rate W = Omega:
///   q_c(t) = [cos(a/2), 0, sin(a/2) cos Wt, sin(a/2) sin Wt]
/// The body x axis then traces a cone of half-angle alpha about reference x:
/// q_c e_x q_c* = (cos a, sin a sin Wt, -sin a cos Wt).
///
/// Body rate: omega = 2 vec(q_c* (x) q_c'). With c = cos(a/2), s = sin(a/2),
/// C = cos Wt, S = sin Wt: q_c* = (c, 0, -sC, -sS), q_c' = (0, 0, -sWS, sWC),
/// and their Hamilton product is (0, -s^2 W, -c s W S, c s W C), so
///   omega(t) = [-2 W sin^2(a/2), -W sin(a) sin Wt, W sin(a) cos Wt]
/// is the body rate of q_c itself: the classical pairing needs no extra
/// factor (tests/motion_test.cpp confirms it by integrating omega finely).
///
/// Relative attitude (identity at tau = 0) with an optional constant body
/// mounting rotation B, so the cone can sit about any body axis:
///   r(tau) = B* (x) q_c(0)* (x) q_c(tau) (x) B,   omega_B(tau) = B* omega(tau) B
/// (for q' = q (x) B: q'* q'' = B* (q* q') B). With B = identity the coning
/// axis is body x.
struct Coning {
  double half_angle_rad = 0.0;         ///< alpha
  double coning_rate_rad_s = 0.0;      ///< Omega (2 pi times the coning frequency)
  Quatd mounting = Quatd::identity();  ///< B, unit

  /// q_c(t) above (not relative: q_c(0) = [cos(a/2), 0, sin(a/2), 0]).
  Quatd cone_attitude(double t_s) const;
  /// omega(t) above, before the mounting rotation.
  Vec3d cone_rate(double t_s) const;

  Vec3d rate_at(double tau_s) const;
  Quatd attitude_at(double tau_s) const;
};

/// One term A sin(w tau + phase) of a SmoothRandom axis.
struct Sinusoid {
  double amplitude_rad_s = 0.0;
  double angular_frequency_rad_s = 0.0;
  double phase_rad = 0.0;
};

/// Bounds for SmoothRandom::draw.
struct SmoothRandomLimits {
  double max_axis_rate_rad_s = 10.0;  ///< sum of |A| per axis is at most this
  double min_frequency_hz = 0.05;
  double max_frequency_hz = 4.0;
};

/// Smooth random motion: omega_i(tau) = sum_j A_ij sin(w_ij tau + p_ij), three
/// terms per axis, parameters drawn from a seeded generator. The truth has no
/// closed form; MotionStream integrates it with integrate_magnus4.
struct SmoothRandom {
  static constexpr int terms_per_axis = 3;
  Sinusoid terms[3][terms_per_axis] = {};

  /// Draws a motion within `limits`: per axis, the amplitudes are split from
  /// a total drawn uniformly in [0.5, 1] * max_axis_rate_rad_s, with random
  /// signs; frequencies uniform in [min, max] Hz; phases uniform in [0, 2 pi).
  static SmoothRandom draw(Xoshiro256StarStar& rng, const SmoothRandomLimits& limits);

  Vec3d rate_at(double tau_s) const;
};

// ---------------------------------------------------------------------------
// Fine integration of a rate function (the truth of SmoothRandom)
// ---------------------------------------------------------------------------

/// Advances the attitude q from tau_begin to tau_end under the body rate
/// rate_fn(tau) with `substeps` equal steps (>= 1) of the 4th-order Magnus
/// method with 2-point Gauss-Legendre nodes c = 1/2 -+ sqrt(3)/6.
///
/// For Y' = A(t) Y the method is Omega = h/2 (A1 + A2) - sqrt(3)/12 h^2 [A1, A2]
/// (Iserles, Munthe-Kaas, Norsett, Zanna, Acta Numerica 2000, sec. 4.1). Body
/// kinematics multiply on the right (q' = q (x) A, A = (0, omega/2)), which
/// flips the commutator's sign; with [A1, A2] = (0, omega1 x omega2 / 2) the
/// rotation vector of one step is
///   phi = h/2 (omega1 + omega2) + sqrt(3)/12 h^2 (omega1 x omega2),
///   q <- unit(q (x) exp(phi/2)).
/// (Same sign as the two-sample coning correction + 2/3 dth1 x dth2: the
/// earlier increment crosses the later.) Global error O(h^4); the tests
/// measure the order and the error of MotionStream's truth.
template <typename RateFn>
constexpr Quatd integrate_magnus4(const RateFn& rate_fn, Quatd q, double tau_begin, double tau_end,
                                  int substeps) {
  constexpr double sqrt3 = 0x1.bb67ae8584caap+0;
  constexpr double c1 = 0.5 - sqrt3 / 6.0;
  constexpr double c2 = 0.5 + sqrt3 / 6.0;
  if (substeps < 1) substeps = 1;
  const double span = tau_end - tau_begin;
  const double h = span / static_cast<double>(substeps);
  for (int i = 0; i < substeps; ++i) {
    // Step start from the index (not by accumulating h) so the nodes do not drift.
    const double a = tau_begin + span * (static_cast<double>(i) / static_cast<double>(substeps));
    const Vec3d w1 = rate_fn(a + c1 * h);
    const Vec3d w2 = rate_fn(a + c2 * h);
    const Vec3d phi = (0.5 * h) * (w1 + w2) + (sqrt3 / 12.0 * h * h) * cross(w1, w2);
    q = unit(q * exp_rotation_vector(phi));
  }
  return q;
}

// ---------------------------------------------------------------------------
// Scenarios
// ---------------------------------------------------------------------------

enum class SegmentKind : std::uint8_t { rest, constant_rate, coning, smooth_random };

/// One stretch of motion. Only the member named by `kind` is used (a plain
/// tagged struct: no heap, no virtual calls, trivially copyable).
struct Segment {
  SegmentKind kind = SegmentKind::rest;
  double duration_s = 0.0;
  ConstantRate constant{};
  Coning coning{};
  SmoothRandom random{};

  static constexpr Segment rest_for(double duration_s) {
    Segment s;
    s.duration_s = duration_s;
    return s;
  }
  static constexpr Segment spin(const Vec3d& rate_rad_s, double duration_s) {
    Segment s;
    s.kind = SegmentKind::constant_rate;
    s.duration_s = duration_s;
    s.constant.rate_rad_s = rate_rad_s;
    return s;
  }
  static constexpr Segment cone(const Coning& c, double duration_s) {
    Segment s;
    s.kind = SegmentKind::coning;
    s.duration_s = duration_s;
    s.coning = c;
    return s;
  }
  static constexpr Segment smooth(const SmoothRandom& r, double duration_s) {
    Segment s;
    s.kind = SegmentKind::smooth_random;
    s.duration_s = duration_s;
    s.random = r;
    return s;
  }

  /// Body rate at tau_s seconds into the segment.
  Vec3d rate_at(double tau_s) const;
  /// True when relative_attitude_at() is exact (all kinds but smooth_random).
  constexpr bool has_closed_form() const { return kind != SegmentKind::smooth_random; }
  /// r(tau) for a closed-form kind; identity for smooth_random (integrate it).
  Quatd relative_attitude_at(double tau_s) const;
};

/// A fixed-capacity list of segments played back to back from an initial
/// attitude. After the last segment the motion is at rest.
class Scenario {
 public:
  static constexpr int max_segments = 16;

  /// Starts at `initial_attitude` (normalised; identity if zero/non-finite).
  explicit Scenario(const Quatd& initial_attitude = Quatd::identity())
      : initial_attitude_(unit(initial_attitude)) {}

  /// Appends a segment. Returns ok; invalid_argument for a duration that is
  /// not finite and > 0; out_of_range when max_segments are already held.
  [[nodiscard]] Status add(const Segment& segment);

  int size() const { return count_; }
  const Segment& segment(int i) const { return segments_[static_cast<std::size_t>(i)]; }
  double duration_s() const { return duration_s_; }
  const Quatd& initial_attitude() const { return initial_attitude_; }

 private:
  std::array<Segment, max_segments> segments_{};
  int count_ = 0;
  double duration_s_ = 0.0;
  Quatd initial_attitude_;
};

/// One gyro sample and the truth it leads to.
struct MotionStep {
  std::uint64_t index = 0;  ///< k
  double t_s = 0.0;         ///< t_k = k dt
  Vec3d rate_rad_s{};       ///< omega(t_k): held over [t_k, t_k + dt)
  Quatd attitude_end{};     ///< truth q(t_{k+1}), body -> reference
};

/// Streams a Scenario as point samples at t_k = k dt (k = 0, 1, ...), each
/// with the truth attitude at the end of its interval, t_{k+1}. A sample
/// exactly on a segment boundary belongs to the later segment. Times are
/// computed as k * dt (never accumulated). The stream holds its own copy of
/// the scenario.
///
/// Truth: closed-form segments give q_start (x) r(tau) directly; smooth_random
/// segments are integrated with integrate_magnus4, `truth_substeps` Magnus
/// steps per sample interval (pro rata, at least one, for an interval cut by
/// a segment boundary). Each segment starts from the truth at the end of the
/// previous one, so the attitude is continuous (the rate may jump).
class MotionStream {
 public:
  /// Default Magnus steps per sample interval. On the varied scenario
  /// (smooth stretches <= 10.5 rad/s per axis, <= 4 Hz) at 1 kHz the truth's
  /// largest error over the 10^6 samples, measured against the same stream
  /// with 32 steps, is 1.5e-11 rad (2 steps: 1.9e-10; 8 steps: 5e-12, the
  /// roundoff floor). tests/motion_test.cpp re-measures it against 16 steps.
  static constexpr int default_truth_substeps = 4;

  /// Preconditions: dt_s finite and > 0, truth_substeps >= 1 (smaller values
  /// are clamped to 1; a bad dt_s makes every sample sit at t = 0).
  MotionStream(const Scenario& scenario, double dt_s, int truth_substeps = default_truth_substeps);

  const Quatd& initial_attitude() const { return scenario_.initial_attitude(); }
  double dt_s() const { return dt_s_; }

  /// The next sample (index 0 first).
  MotionStep next();

 private:
  void advance_truth_to(double t_s);
  double segment_end_s() const { return segment_start_s_ + scenario_.segment(segment_).duration_s; }
  Quatd truth_in_segment(double t_s) const;

  Scenario scenario_;
  double dt_s_;
  int truth_substeps_;
  std::uint64_t k_ = 0;
  int segment_ = 0;               // current segment (== size(): past the end)
  double segment_start_s_ = 0.0;  // its start time
  Quatd segment_start_q_;         // truth at its start
  double truth_t_s_ = 0.0;        // time of truth_q_
  Quatd truth_q_;                 // latest truth
};

// ---------------------------------------------------------------------------
// Random helpers and the standard scenario
// ---------------------------------------------------------------------------

/// Uniform on the unit sphere (z uniform in [-1, 1), azimuth uniform).
Vec3d random_unit_vector(Xoshiro256StarStar& rng);

/// Uniform on the unit quaternions (K. Shoemake, "Uniform random rotations",
/// Graphics Gems III, 1992), with w >= 0.
Quatd random_attitude(Xoshiro256StarStar& rng);

/// The "varied" scenario of the accuracy claim: 1000 s (10^6 samples at
/// 1 kHz) of 13 segments -- constant-rate spins about several axes up to
/// 2000 deg/s, classical coning at four (alpha, f) pairs, and four smooth
/// random stretches -- from a random initial attitude. `seed` drives every
/// random choice (spin axes, mountings, sinusoids, start attitude); the
/// segment list itself is fixed and listed in src/motion.cpp. No sample
/// clips a +-2000 deg/s, 16.4 LSB/dps gyro (per-axis rates <= 1990 deg/s).
[[nodiscard]] Status make_varied_scenario(std::uint64_t seed, Scenario& out);

/// Total length of make_varied_scenario's motion.
inline constexpr double varied_scenario_duration_s = 1000.0;

}  // namespace sora::sim
