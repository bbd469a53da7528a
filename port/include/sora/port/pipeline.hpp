// SPDX-License-Identifier: MIT
// sora::port — the gyro -> integrator glue a firmware main loop or interrupt
// handler calls: reads what the driver has (register or FIFO), calibrates,
// feeds every sample to the integrator exactly once with its real dt, and
// counts samples integrated, skipped and lost.
//
// Works with any driver exposing read_available(Span<GyroSample>,
// ReadResult&), scale() and configured() (all five in sora/port/drivers),
// and any integrator exposing set_raw_scale(k) and update_raw(Vec3<int16_t>)
// (sora::SoraIntegrator<float/double>, sora::SoraIntegratorFixed): the
// per-sample path is the integrators' raw fast path, integer calibration,
// no float conversion of counts in the pipeline.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "sora/port/calibration.hpp"
#include "sora/port/gyro.hpp"
#include "sora/port/span.hpp"
#include "sora/status.hpp"
#include "sora/vec3.hpp"

namespace sora::port {
namespace detail {

template <typename I, typename = void>
struct has_make_raw_scale : std::false_type {};
template <typename I>
struct has_make_raw_scale<I, std::void_t<decltype(I::make_raw_scale(0.0))>> : std::true_type {};
template <typename I, typename = void>
struct has_raw_scale_type : std::false_type {};
template <typename I>
struct has_raw_scale_type<I, std::void_t<typename I::RawScale>> : std::true_type {};

/// The integrator's raw-scale argument for k in rad per LSB, in order of
/// preference: Integrator::make_raw_scale(k) when it has one (the most
/// precise form it accepts); Integrator::RawScale::from_double(k) (the
/// fixed integrator's FixedScale); else a cast to Integrator::Scalar.
template <typename Integrator>
constexpr auto make_raw_scale(double k) {
  if constexpr (has_make_raw_scale<Integrator>::value) {
    return Integrator::make_raw_scale(k);
  } else if constexpr (has_raw_scale_type<Integrator>::value) {
    return Integrator::RawScale::from_double(k);
  } else {
    return static_cast<typename Integrator::Scalar>(k);
  }
}

constexpr bool is_clipped(const Vec3<std::int16_t>& v) {
  for (int i = 0; i < 3; ++i) {
    if (v[i] == INT16_MAX || v[i] == INT16_MIN) return true;
  }
  return false;
}

}  // namespace detail

/// Running totals (each wraps at 2^32).
struct PipelineCounters {
  std::uint32_t integrated = 0;  ///< samples applied to the integrator
  std::uint32_t skipped = 0;     ///< read but not applied (invalid word, integrator refused)
  std::uint32_t lost = 0;        ///< dropped by the chip (FIFO overflow, failed FIFO burst)
  std::uint32_t clipped = 0;     ///< integrated, but an axis sat at a rail (saturated sensor)
};

template <typename Driver, typename Integrator, std::size_t BatchSize = 16>
class GyroPipeline {
  static_assert(BatchSize >= 1, "a batch holds at least one sample");

 public:
  /// Upper bound on driver reads per poll(), so one call has a bounded cost
  /// even if the chip produces samples as fast as they are read. The
  /// pipeline reads again only while the driver says more are waiting (a
  /// FIFO), so a register sample is never read twice in one poll.
  static constexpr int max_reads_per_poll = 8;

  GyroPipeline(Driver& driver, Integrator& integrator) : driver_(driver), integrator_(integrator) {}

  /// Takes the driver's active scale and the calibration. Returns ok;
  /// failed_precondition (driver not configured); invalid_argument (mounting
  /// not a signed permutation, bias NaN/Inf or beyond +-32768 LSB, or the
  /// integrator refused the scale). Float/double arithmetic: start-up only.
  [[nodiscard]] Status start(const GyroCalibration& calibration = {}) {
    started_ = false;
    if (!driver_.configured()) return Status::failed_precondition;
    if (!is_valid(calibration.mounting)) return Status::invalid_argument;
    scale_ = driver_.scale();
    if (!(scale_.rad_s_per_lsb() > 0.0) || scale_.odr_dt_ns == 0) return Status::failed_precondition;
    Status s = bias_.set_bias(calibration.bias_rad_s, scale_.rad_s_per_lsb());
    if (s != Status::ok) return s;
    mounting_ = calibration.mounting;
    s = set_dt(scale_.odr_dt_ns);
    if (s != Status::ok) return s;
    have_timestamp_ = false;
    started_ = true;
    return Status::ok;
  }

  /// Reads and integrates what is available, each sample with the ODR-based
  /// dt its driver tagged it with. Returns ok; data_loss when the chip lost
  /// samples (counted; everything read is still integrated); failed_precondition
  /// (not started, or the driver's own: the chip reset itself and the driver
  /// unconfigured; configure() the driver and start() again); or the driver's
  /// bus status (samples read before the failure are integrated).
  [[nodiscard]] Status poll() { return run(false, 0); }

  /// As poll(), with the caller's timestamp (ns, monotonic) of "now": the
  /// time since the previous call that read samples is spread evenly over
  /// the samples the chip held, dt = (now - then) / n (n: FIFO count when
  /// the drain began, 1 for a register sample). The first call, and a call
  /// whose timestamp does not advance, use the ODR dt; the latter also
  /// returns invalid_argument (after integrating, so no sample is dropped).
  [[nodiscard]] Status poll(std::uint64_t timestamp_ns) { return run(true, timestamp_ns); }

  const PipelineCounters& counters() const { return counters_; }
  bool started() const { return started_; }

 private:
  Status run(bool timed, std::uint64_t now_ns) {
    if (!started_) return Status::failed_precondition;
    GyroSample batch[BatchSize] = {};
    Status result = Status::ok;
    std::uint32_t poll_dt_ns = 0;  // caller-clock dt for this poll, 0: keep the ODR dt
    bool first_read = true;
    for (int r = 0; r < max_reads_per_poll; ++r) {
      ReadResult got{};
      const Status s = driver_.read_available(Span<GyroSample>(batch), got);
      counters_.lost += got.lost;
      counters_.skipped += got.invalid;
      if (s != Status::ok) result = s;
      if (timed && got.samples > 0) {
        if (first_read) {
          first_read = false;
          if (!caller_dt(now_ns, got.available > got.samples ? got.available : got.samples,
                         poll_dt_ns) &&
              result == Status::ok) {
            result = Status::invalid_argument;
          }
        }
        if (poll_dt_ns > 0) {
          for (std::size_t i = 0; i < got.samples; ++i) batch[i].dt_ns = poll_dt_ns;
        }
      }
      integrate(batch, got.samples);
      if ((s != Status::ok && s != Status::data_loss) || !got.more) break;
    }
    return result;
  }

  // The caller-clock dt for a poll whose first read found n samples waiting:
  // the time since the previous poll that read samples, over n. dt_ns = 0
  // (use the ODR) on the first such poll; false for a timestamp that did
  // not advance.
  bool caller_dt(std::uint64_t now_ns, std::size_t n, std::uint32_t& dt_ns) {
    dt_ns = 0;
    const bool had = have_timestamp_;
    const std::uint64_t then = last_timestamp_ns_;
    if (!had || now_ns > then) last_timestamp_ns_ = now_ns;
    have_timestamp_ = true;
    if (!had) return true;
    if (now_ns <= then) return false;
    const std::uint64_t dt = (now_ns - then) / n;
    if (dt > 0 && dt <= UINT32_MAX) dt_ns = static_cast<std::uint32_t>(dt);
    return true;
  }

  void integrate(const GyroSample* batch, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      const GyroSample& g = batch[i];
      if (g.dt_ns != dt_ns_ && set_dt(g.dt_ns) != Status::ok) {
        ++counters_.skipped;
        continue;
      }
      const bool clipped = detail::is_clipped(g.raw);
      const Vec3<std::int16_t> body = apply_mounting(mounting_, bias_.apply(g.raw));
      const Status s = integrator_.update_raw(body);
      // data_loss from update_raw: a rail value, still integrated.
      if (s == Status::ok || s == Status::data_loss) {
        ++counters_.integrated;
        if (clipped) ++counters_.clipped;
      } else {
        ++counters_.skipped;
      }
    }
  }

  Status set_dt(std::uint32_t dt_ns) {
    if (dt_ns == 0) return Status::invalid_argument;
    const double k = scale_.rad_s_per_lsb() * static_cast<double>(dt_ns) * 1e-9;
    const Status s = integrator_.set_raw_scale(detail::make_raw_scale<Integrator>(k));
    if (s == Status::ok) dt_ns_ = dt_ns;
    return s;
  }

  Driver& driver_;
  Integrator& integrator_;
  GyroScale scale_{};
  BiasRemover bias_{};
  MountingMatrix mounting_{};
  PipelineCounters counters_{};
  std::uint32_t dt_ns_ = 0;
  std::uint64_t last_timestamp_ns_ = 0;
  bool have_timestamp_ = false;
  bool started_ = false;
};

}  // namespace sora::port
