// SPDX-License-Identifier: MIT
#include "sora/sim/motion.hpp"

#include "sora/scalar.hpp"

namespace sora::sim {

namespace {

constexpr double two_pi = 2.0 * Constants<double>::pi;

// Ceiling of a non-negative x that is far below 2^31 (no <cmath>).
int ceil_positive(double x) {
  const auto whole = static_cast<int>(x);
  return static_cast<double>(whole) < x ? whole + 1 : whole;
}

}  // namespace

// ---------------------------------------------------------------------------
// Coning
// ---------------------------------------------------------------------------

Quatd Coning::cone_attitude(double t_s) const {
  const SinCos<double> half = sora::sincos(0.5 * half_angle_rad);
  const SinCos<double> phase = sora::sincos(coning_rate_rad_s * t_s);
  return {half.cos, 0.0, half.sin * phase.cos, half.sin * phase.sin};
}

Vec3d Coning::cone_rate(double t_s) const {
  const double w = coning_rate_rad_s;
  const double s_half = sora::sin(0.5 * half_angle_rad);
  const double s_full = sora::sin(half_angle_rad);
  const SinCos<double> phase = sora::sincos(w * t_s);
  return {-2.0 * w * s_half * s_half, -w * s_full * phase.sin, w * s_full * phase.cos};
}

Vec3d Coning::rate_at(double tau_s) const {
  return rotate(conjugate(mounting), cone_rate(tau_s));
}

Quatd Coning::attitude_at(double tau_s) const {
  const Quatd relative = conjugate(cone_attitude(0.0)) * cone_attitude(tau_s);
  return unit(conjugate(mounting) * relative * mounting);
}

// ---------------------------------------------------------------------------
// SmoothRandom
// ---------------------------------------------------------------------------

SmoothRandom SmoothRandom::draw(Xoshiro256StarStar& rng, const SmoothRandomLimits& limits) {
  SmoothRandom m;
  for (auto& axis : m.terms) {
    // Split a total amplitude into weights in [0.2, 1), so no term vanishes.
    double weights[terms_per_axis] = {};
    double weight_sum = 0.0;
    for (double& w : weights) {
      w = rng.uniform(0.2, 1.0);
      weight_sum += w;
    }
    const double total = rng.uniform(0.5, 1.0) * limits.max_axis_rate_rad_s;
    for (int j = 0; j < terms_per_axis; ++j) {
      Sinusoid& term = axis[j];
      const double sign = rng.uniform01() < 0.5 ? -1.0 : 1.0;
      term.amplitude_rad_s = sign * total * (weights[j] / weight_sum);
      term.angular_frequency_rad_s =
          two_pi * rng.uniform(limits.min_frequency_hz, limits.max_frequency_hz);
      term.phase_rad = rng.uniform(0.0, two_pi);
    }
  }
  return m;
}

Vec3d SmoothRandom::rate_at(double tau_s) const {
  Vec3d rate{};
  for (int i = 0; i < 3; ++i) {
    double sum = 0.0;
    for (const Sinusoid& term : terms[i]) {
      sum +=
          term.amplitude_rad_s * sora::sin(term.angular_frequency_rad_s * tau_s + term.phase_rad);
    }
    rate[i] = sum;
  }
  return rate;
}

// ---------------------------------------------------------------------------
// Segment, Scenario
// ---------------------------------------------------------------------------

Vec3d Segment::rate_at(double tau_s) const {
  switch (kind) {
    case SegmentKind::rest:
      return {};
    case SegmentKind::constant_rate:
      return constant.rate_at(tau_s);
    case SegmentKind::coning:
      return coning.rate_at(tau_s);
    case SegmentKind::smooth_random:
      return random.rate_at(tau_s);
  }
  return {};
}

Quatd Segment::relative_attitude_at(double tau_s) const {
  switch (kind) {
    case SegmentKind::rest:
      return Quatd::identity();
    case SegmentKind::constant_rate:
      return constant.attitude_at(tau_s);
    case SegmentKind::coning:
      return coning.attitude_at(tau_s);
    case SegmentKind::smooth_random:
      return Quatd::identity();
  }
  return Quatd::identity();
}

Status Scenario::add(const Segment& segment) {
  if (!(segment.duration_s > 0.0) || !is_finite(segment.duration_s)) {
    return Status::invalid_argument;
  }
  if (count_ >= max_segments) return Status::out_of_range;
  segments_[static_cast<std::size_t>(count_)] = segment;
  ++count_;
  duration_s_ += segment.duration_s;
  return Status::ok;
}

// ---------------------------------------------------------------------------
// MotionStream
// ---------------------------------------------------------------------------

MotionStream::MotionStream(const Scenario& scenario, double dt_s, int truth_substeps)
    : scenario_(scenario),
      dt_s_(dt_s > 0.0 && is_finite(dt_s) ? dt_s : 0.0),
      truth_substeps_(truth_substeps < 1 ? 1 : truth_substeps),
      segment_start_q_(scenario.initial_attitude()),
      truth_q_(scenario.initial_attitude()) {}

Quatd MotionStream::truth_in_segment(double t_s) const {
  const Segment& seg = scenario_.segment(segment_);
  const double tau_s = t_s - segment_start_s_;
  if (seg.has_closed_form()) return unit(segment_start_q_ * seg.relative_attitude_at(tau_s));
  // Integrate from the latest truth; the number of Magnus steps is pro rata
  // to the fraction of a sample interval covered, at least one.
  const double span_s = t_s - truth_t_s_;
  const int steps =
      dt_s_ > 0.0 ? ceil_positive(static_cast<double>(truth_substeps_) * span_s / dt_s_ - 1e-9) : 1;
  return integrate_magnus4([&seg](double tau) { return seg.rate_at(tau); }, truth_q_,
                           truth_t_s_ - segment_start_s_, tau_s, steps < 1 ? 1 : steps);
}

void MotionStream::advance_truth_to(double t_s) {
  // Finish every segment that ends at or before t_s; the next one starts from
  // the truth at that boundary.
  while (segment_ < scenario_.size() && t_s >= segment_end_s()) {
    const double end_s = segment_end_s();
    truth_q_ = truth_in_segment(end_s);
    truth_t_s_ = end_s;
    segment_start_q_ = truth_q_;
    segment_start_s_ = end_s;
    ++segment_;
  }
  // Within the segment (nothing to do if the truth is already at t_s);
  // past the last one the motion is at rest and the attitude holds.
  if (segment_ < scenario_.size() && t_s != truth_t_s_) truth_q_ = truth_in_segment(t_s);
  truth_t_s_ = t_s;
}

MotionStep MotionStream::next() {
  MotionStep step;
  step.index = k_;
  step.t_s = static_cast<double>(k_) * dt_s_;
  advance_truth_to(step.t_s);  // a no-op except where t_k is on a boundary
  step.rate_rad_s = segment_ < scenario_.size()
                        ? scenario_.segment(segment_).rate_at(step.t_s - segment_start_s_)
                        : Vec3d{};
  ++k_;
  advance_truth_to(static_cast<double>(k_) * dt_s_);
  step.attitude_end = truth_q_;
  return step;
}

// ---------------------------------------------------------------------------
// Random helpers, the varied scenario
// ---------------------------------------------------------------------------

Vec3d random_unit_vector(Xoshiro256StarStar& rng) {
  const double z = rng.uniform(-1.0, 1.0);
  const double r = sora::sqrt(1.0 - z * z);
  const SinCos<double> azimuth = sora::sincos(rng.uniform(0.0, two_pi));
  return {r * azimuth.cos, r * azimuth.sin, z};
}

Quatd random_attitude(Xoshiro256StarStar& rng) {
  const double u1 = rng.uniform01();
  const SinCos<double> a = sora::sincos(rng.uniform(0.0, two_pi));
  const SinCos<double> b = sora::sincos(rng.uniform(0.0, two_pi));
  const double r1 = sora::sqrt(1.0 - u1);
  const double r2 = sora::sqrt(u1);
  Quatd q{r2 * b.cos, r1 * a.sin, r1 * a.cos, r2 * b.sin};
  if (q.w < 0.0) q = -q;
  return unit(q);
}

namespace {

// A spin axis with no component above 0.97, so 2000 deg/s about it stays
// below 1940 deg/s per sensor axis (the +-2000 deg/s range clips at 1998).
Vec3d random_skew_axis(Xoshiro256StarStar& rng) {
  for (;;) {
    const Vec3d axis = random_unit_vector(rng);
    if (abs(axis.x) <= 0.97 && abs(axis.y) <= 0.97 && abs(axis.z) <= 0.97) return axis;
  }
}

Coning cone(double half_angle_deg, double frequency_hz, Xoshiro256StarStar& rng) {
  Coning c;
  c.half_angle_rad = half_angle_deg * deg_to_rad;
  c.coning_rate_rad_s = two_pi * frequency_hz;
  c.mounting = random_attitude(rng);
  return c;
}

}  // namespace

Status make_varied_scenario(std::uint64_t seed, Scenario& out) {
  Xoshiro256StarStar rng(seed);
  out = Scenario(random_attitude(rng));
  const double dps = deg_to_rad;
  SmoothRandomLimits smooth;  // <= 600 deg/s per axis, 0.05..4 Hz
  smooth.max_axis_rate_rad_s = 600.0 * dps;
  smooth.min_frequency_hz = 0.05;
  smooth.max_frequency_hz = 4.0;

  // |omega| of classical coning is 2 W sin(alpha/2): 2.7, 16.4, 6.3 and
  // 2.7 rad/s for the four cones below. Durations add up to 1000 s.
  // Added one at a time (each Segment is ~300 bytes: no big temporary array
  // on a small target's stack); the draws happen in this order.
  Status status = Status::ok;
  const auto add = [&out, &status](const Segment& s) {
    if (status == Status::ok) status = out.add(s);
  };
  add(Segment::spin((2000.0 * dps) * random_skew_axis(rng), 40.0));
  add(Segment::cone(cone(0.5, 50.0, rng), 60.0));
  add(Segment::smooth(SmoothRandom::draw(rng, smooth), 120.0));
  add(Segment::spin({1990.0 * dps, 0.0, 0.0}, 30.0));  // 32636 counts: just below full scale
  add(Segment::cone(cone(15.0, 10.0, rng), 60.0));
  add(Segment::spin((1500.0 * dps) * random_skew_axis(rng), 50.0));
  add(Segment::smooth(SmoothRandom::draw(rng, smooth), 150.0));
  add(Segment::cone(cone(60.0, 1.0, rng), 60.0));
  add(Segment::spin({0.0, -1200.0 * dps, 0.0}, 30.0));
  add(Segment::smooth(SmoothRandom::draw(rng, smooth), 150.0));
  add(Segment::spin((2000.0 * dps) * random_skew_axis(rng), 40.0));
  add(Segment::cone(cone(5.0, 5.0, rng), 60.0));
  add(Segment::smooth(SmoothRandom::draw(rng, smooth), 150.0));
  return status;
}

}  // namespace sora::sim
