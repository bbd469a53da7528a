// SPDX-License-Identifier: MIT
// sora::sim_io — host-only trace input: one gyro sample with optional truth,
// and the source interface every reader and generator stream implements.
//
// Host only (std::string, virtual calls): the heap-free models of
// sora::host_sim never include this. Conventions (sora/conventions.hpp):
// rates are body-frame rad/s; truth is a Hamilton quaternion, scalar first,
// body -> reference. Sample k is held over [t_k, t_{k+1}) (zero-order hold,
// the convention of sora/sim/quantize.hpp), and its truth is the attitude at
// t_k itself.
#pragma once

#include <cstdint>
#include <string>

#include "sora/quat.hpp"
#include "sora/vec3.hpp"

namespace sora::sim_io {

using Vec3d = Vec3<double>;
using Quatd = Quat<double>;

/// One trace row.
struct TraceSample {
  double t_s = 0.0;    ///< time since the trace's first sample (s), increasing
  Vec3d rate_rad_s{};  ///< body-frame angular rate (rad/s), finite
  bool has_truth = false;
  Quatd truth{};  ///< unit truth attitude at t_s; meaningful iff has_truth
  /// The step from the previous sample is a gap in the recording: longer
  /// than the reader's gap threshold (TraceReader::set_gap_threshold_s).
  bool after_gap = false;
};

/// Where and why a trace could not be read. line and column are 1-based;
/// 0 means "not about one line / column" (e.g. a file that cannot be opened).
struct TraceError {
  std::string file;
  std::uint64_t line = 0;
  std::uint32_t column = 0;
  std::string message;

  /// "file:line:column: message", leaving out the parts that are 0.
  std::string to_string() const;
};

enum class [[nodiscard]] TraceRead : std::uint8_t{
    sample,        ///< the out-parameter holds the next sample
    end_of_trace,  ///< no more samples (the out-parameter is unchanged)
    error,         ///< malformed input: error() says where; the stream stops
};

/// The fields of a sample, for TraceSource::column_of.
enum class TraceField : std::uint8_t { time, rate };

/// A stream of samples: a file reader, or a generator (sora-sim's default
/// scenario). Single pass; a source cannot be rewound.
class TraceSource {
 public:
  virtual ~TraceSource() = default;
  virtual TraceRead next(TraceSample& out) = 0;
  /// The error of the last next() that returned TraceRead::error.
  virtual const TraceError& error() const = 0;
  /// True when the source carries truth columns (individual samples may still
  /// lack truth: has_truth == false marks a gap).
  virtual bool has_truth_columns() const = 0;
  /// Absolute time (s) of the first sample, as recorded (t_s is relative to
  /// it). Known once the first sample has been read; 0 before.
  virtual double start_time_s() const { return 0.0; }
  /// Where the stream is: the file and line of the last sample returned
  /// (message empty), for errors found downstream of the reader (a gyro
  /// path failure, a resampling limit). Empty for a generator.
  virtual TraceError where() const { return {}; }
  /// The 1-based column a field is read from, for where() messages about
  /// that field (a time that does not advance, a rate the gyro path could
  /// not take); 0 when unknown (a generator).
  virtual std::uint32_t column_of(TraceField /*field*/) const { return 0; }
  /// Fraction of the input consumed, in [0, 1]; negative when unknown.
  virtual double progress() const { return -1.0; }
  /// Short description for summaries ("file.csv (csv)").
  virtual std::string description() const = 0;
};

}  // namespace sora::sim_io
