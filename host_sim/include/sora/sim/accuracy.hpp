// SPDX-License-Identifier: MIT
// sora::sim — accuracy harness: the same quantised gyro stream, fed to every
// integrator under test and to the double reference, errors compared per step.
//
// For each sample k of a motion stream (sora/sim/motion.hpp):
//   counts_k = quantize(omega(t_k))                       (sora/sim/quantize.hpp)
//   reference: ReferenceIntegrator, phi = double(counts) * rad_per_lsb * dt
//   each candidate: its own update from the same counts_k
//   after the update, every attitude is compared (angle_between, rad) with
//     * the reference            -> the candidate's own numerical error;
//     * the generator's truth at t_{k+1} -> error including quantisation and
//       zero-order-hold sampling, which no integrator can remove.
// and the reference is compared with the truth too (that row is the floor set
// by the sensor model, not an integrator error).
//
// A candidate is any object with these members (duck-typed; see
// SoraCandidate<T> and make_candidate() below for ready-made ones):
//   const char* name() const;              // label for reports
//   double target_rad() const;             // allowed final and max error vs
//                                          // the reference; <= 0: no target
//   void start(const Quat<double>& q0, const SampleFormat& format);
//   Status update(const RawCounts& counts);  // one sample
//   Quat<double> attitude() const;         // body -> reference
//
// Heap-free and free of I/O: the report is a plain struct; tools print it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <utility>

#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/quat.hpp"
#include "sora/rotation.hpp"
#include "sora/sim/motion.hpp"
#include "sora/sim/quantize.hpp"
#include "sora/sim/reference.hpp"
#include "sora/status.hpp"

namespace sora::sim {

// ---------------------------------------------------------------------------
// The accuracy claim
// ---------------------------------------------------------------------------

/// Orientation error allowed for SoraIntegrator<float>, final and maximum
/// over the run, against the double reference of the same samples (the
/// project's accuracy claim for float32 over 10^6 samples at 1 kHz).
inline constexpr double float32_target_rad = 1e-4;

/// The same bound for the fixed-point (Q2.30) integrator.
inline constexpr double fixed_q30_target_rad = 1e-5;

/// Samples and rate of the claim: 10^6 samples at 1 kHz.
inline constexpr std::uint64_t claim_samples = 1000000;
inline constexpr double claim_dt_s = 1e-3;

// ---------------------------------------------------------------------------
// Statistics
// ---------------------------------------------------------------------------

/// Running error statistics of one comparison (angles in rad).
struct ErrorStats {
  std::uint64_t count = 0;
  double final_rad = 0.0;    ///< error after the last sample
  double max_rad = 0.0;      ///< largest error over the run
  double sum_sq_rad2 = 0.0;  ///< sum of squared errors

  constexpr void add(double error_rad) {
    ++count;
    final_rad = error_rad;
    if (error_rad > max_rad || error_rad != error_rad) max_rad = error_rad;  // NaN sticks
    sum_sq_rad2 += error_rad * error_rad;
  }
  /// Root mean square of the errors (0 before the first sample).
  constexpr double rms_rad() const {
    return count == 0 ? 0.0 : sora::sqrt(sum_sq_rad2 / static_cast<double>(count));
  }
};

// ---------------------------------------------------------------------------
// Sample format and candidates
// ---------------------------------------------------------------------------

/// How samples reach an integrator: one quantised gyro, one sample period.
struct SampleFormat {
  GyroQuantizer gyro{};
  double dt_s = claim_dt_s;

  /// Rotation per count per sample (rad): the k = rad_per_lsb * dt that a
  /// raw-count integrator precomputes.
  constexpr double rad_per_count() const { return gyro.rad_s_per_lsb() * dt_s; }
};

/// Any sora integrator (SoraIntegrator<T>, SoraIntegratorFixed: they share
/// reset_to, set_raw_scale, make_raw_scale, update_raw, orientation_as) as a
/// candidate, fed the way firmware would: through the raw-count fast path,
/// with the scale k = rad_per_lsb * dt converted once to the integrator's own
/// scale type (phi = k * counts). The start attitude is converted too, so the
/// error includes the representation of k and q0, as it would on a target.
template <typename Integrator>
class IntegratorCandidate {
 public:
  constexpr IntegratorCandidate(const char* name, double target_rad)
      : name_(name), target_rad_(target_rad) {}

  constexpr const char* name() const { return name_; }
  constexpr double target_rad() const { return target_rad_; }

  constexpr void start(const Quat<double>& q0, const SampleFormat& format) {
    integrator_.reset_to(q0);
    scale_status_ = integrator_.set_raw_scale(Integrator::make_raw_scale(format.rad_per_count()));
  }
  /// The integrator's own status: ok, data_loss for a clipped sample (still
  /// integrated), or the set_raw_scale() failure of start().
  constexpr Status update(const RawCounts& counts) {
    if (scale_status_ != Status::ok) return scale_status_;
    return integrator_.update_raw(Vec3<std::int16_t>{counts[0], counts[1], counts[2]});
  }
  constexpr Quat<double> attitude() const { return integrator_.template orientation_as<double>(); }

 private:
  const char* name_;
  double target_rad_;
  Status scale_status_ = Status::failed_precondition;
  Integrator integrator_{};
};

template <typename T>
using SoraCandidate = IntegratorCandidate<SoraIntegrator<T>>;
using FixedCandidate = IntegratorCandidate<SoraIntegratorFixed>;

/// A candidate made of three callables, for plugging in an integrator with
/// one expression (e.g. the fixed-point one through its raw-count path):
///   factory(const Quat<double>& q0, const SampleFormat&) -> State
///   feed(State&, const RawCounts&) -> Status
///   read(const State&) -> Quat<double>
/// State is held in a std::optional (no heap) and rebuilt by every start().
template <typename Factory, typename Feed, typename Read>
class CallableCandidate {
 public:
  using State = std::invoke_result_t<const Factory&, const Quat<double>&, const SampleFormat&>;

  constexpr CallableCandidate(const char* name, double target_rad, Factory factory, Feed feed,
                              Read read)
      : name_(name),
        target_rad_(target_rad),
        factory_(std::move(factory)),
        feed_(std::move(feed)),
        read_(std::move(read)) {}

  constexpr const char* name() const { return name_; }
  constexpr double target_rad() const { return target_rad_; }
  void start(const Quat<double>& q0, const SampleFormat& format) {
    state_.emplace(factory_(q0, format));
  }
  /// failed_precondition before start().
  Status update(const RawCounts& counts) {
    return state_ ? feed_(*state_, counts) : Status::failed_precondition;
  }
  Quat<double> attitude() const { return state_ ? read_(*state_) : Quat<double>::identity(); }

 private:
  const char* name_;
  double target_rad_;
  Factory factory_;
  Feed feed_;
  Read read_;
  std::optional<State> state_;
};

template <typename Factory, typename Feed, typename Read>
constexpr CallableCandidate<Factory, Feed, Read> make_candidate(const char* name, double target_rad,
                                                                Factory factory, Feed feed,
                                                                Read read) {
  return {name, target_rad, std::move(factory), std::move(feed), std::move(read)};
}

// ---------------------------------------------------------------------------
// The run
// ---------------------------------------------------------------------------

struct CandidateResult {
  const char* name = "";
  double target_rad = 0.0;
  ErrorStats vs_reference;           ///< the integrator's numerical error
  ErrorStats vs_truth;               ///< including quantisation and sampling
  std::uint64_t failed_updates = 0;  ///< updates that returned a non-ok status
  Status first_failure = Status::ok;

  /// True when there is no target, or when every update succeeded and the
  /// final and max errors vs the reference are within it.
  constexpr bool meets_target() const {
    if (!(target_rad > 0.0)) return true;
    return failed_updates == 0 && vs_reference.final_rad <= target_rad &&
           vs_reference.max_rad <= target_rad;
  }

  /// The same test for a run whose truth is exact for the quantised samples
  /// (ConstantRateCheck): every update succeeded and the final error against
  /// the truth is within the target (true when there is no target).
  constexpr bool meets_target_vs_exact_truth() const {
    if (!(target_rad > 0.0)) return true;
    return failed_updates == 0 && vs_truth.final_rad <= target_rad;
  }
};

template <std::size_t N>
struct AccuracyReport {
  std::uint64_t samples = 0;
  double dt_s = 0.0;
  std::uint64_t clipped_samples = 0;  ///< samples with an axis saturated (data_loss)
  std::uint64_t invalid_samples = 0;  ///< samples the quantiser rejected (NaN rate)
  std::int32_t peak_abs_counts = 0;   ///< largest |count| on any axis
  double peak_rate_rad_s = 0.0;       ///< largest |omega(t_k)| of the generator
  double rotation_angle_rad = 0.0;    ///< sum of |phi| over the reference's samples
  ErrorStats reference_vs_truth;      ///< quantisation + sampling: the floor
  std::array<CandidateResult, N> candidates{};

  constexpr bool all_targets_met() const {
    for (const CandidateResult& c : candidates) {
      if (!c.meets_target()) return false;
    }
    return true;
  }
};

/// Feeds `samples` samples of `stream` (anything with initial_attitude() and
/// next() -> MotionStep) to the reference and to every candidate, all started
/// at the stream's initial attitude, and returns the statistics.
template <typename Stream, typename... Candidates>
AccuracyReport<sizeof...(Candidates)> run_accuracy(Stream& stream, std::uint64_t samples,
                                                   const SampleFormat& format,
                                                   Candidates&... candidates) {
  AccuracyReport<sizeof...(Candidates)> report;
  report.samples = samples;
  report.dt_s = format.dt_s;
  const Quat<double> q0 = stream.initial_attitude();
  ReferenceIntegrator reference(q0);
  (candidates.start(q0, format), ...);
  {
    std::size_t i = 0;
    ((report.candidates[i].name = candidates.name(),
      report.candidates[i].target_rad = candidates.target_rad(), ++i),
     ...);
  }

  for (std::uint64_t k = 0; k < samples; ++k) {
    const MotionStep step = stream.next();
    const double rate_sq = squared_norm(step.rate_rad_s);
    if (rate_sq > report.peak_rate_rad_s * report.peak_rate_rad_s) {
      report.peak_rate_rad_s = sora::sqrt(rate_sq);
    }

    RawCounts counts{};
    const Status quantized = format.gyro.quantize(step.rate_rad_s, counts);
    if (quantized == Status::data_loss) ++report.clipped_samples;
    if (quantized == Status::invalid_argument) ++report.invalid_samples;
    for (const std::int16_t c : counts) {
      const std::int32_t magnitude = c < 0 ? -static_cast<std::int32_t>(c) : c;
      if (magnitude > report.peak_abs_counts) report.peak_abs_counts = magnitude;
    }

    const Vec3<double> rate_q = format.gyro.rate_rad_s<double>(counts);
    if (reference.update(rate_q, format.dt_s) == Status::ok) {
      report.rotation_angle_rad += format.dt_s * norm(rate_q);
    }
    const Quat<double>& q_ref = reference.orientation();
    report.reference_vs_truth.add(angle_between(q_ref, step.attitude_end));

    std::size_t i = 0;
    (
        [&] {
          CandidateResult& r = report.candidates[i++];
          const Status s = candidates.update(counts);
          if (s != Status::ok) {
            if (r.failed_updates == 0) r.first_failure = s;
            ++r.failed_updates;
          }
          const Quat<double> q = candidates.attitude();
          r.vs_reference.add(angle_between(q, q_ref));
          r.vs_truth.add(angle_between(q, step.attitude_end));
        }(),
        ...);
  }
  return report;
}

// ---------------------------------------------------------------------------
// Standard runs
// ---------------------------------------------------------------------------

/// The constant-rate check: 1000 full turns about the skew axis (1, 4, 8)/9
/// at 360 deg/s, 10^6 samples at 1 kHz. The rate is exactly representable in
/// counts -- (656, 2624, 5248) LSB, |.| = 9 * 656 = 5904 LSB = 360 deg/s at
/// 16.4 LSB/dps -- so the quantised stream is the motion itself and its exact
/// closed form is known: after 1000 whole turns the attitude is the start
/// attitude again (exp(1000 * 2 pi * n / 2) = cos(1000 pi) = +1).
struct ConstantRateCheck {
  RawCounts counts{656, 2624, 5248};
  std::uint64_t samples = claim_samples;
  double turns = 1000.0;
  /// An arbitrary non-trivial start attitude (normalised by the scenario).
  Quat<double> initial_attitude{0.8, 0.2, -0.3, 0.4};

  /// Body rate of the check under `format`: counts * rad_per_lsb (double).
  constexpr Vec3<double> rate_rad_s(const SampleFormat& format) const {
    return format.gyro.rate_rad_s<double>(counts);
  }
  /// A one-segment scenario spinning at rate_rad_s() for samples * dt.
  /// Status as Scenario::add.
  [[nodiscard]] Status scenario(const SampleFormat& format, Scenario& out) const {
    out = Scenario(initial_attitude);
    return out.add(Segment::spin(rate_rad_s(format), static_cast<double>(samples) * format.dt_s));
  }
};

}  // namespace sora::sim
