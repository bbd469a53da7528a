// SPDX-License-Identifier: MIT
// sora::sim_io — streaming readers for recorded gyro traces.
//
// Three layouts, one reader; the format is chosen by the header line:
//   csv    generic CSV with a header naming the columns (any order, extra
//          columns ignored):
//            time  t_s | t_ms | t_us | t_ns  (also time_*, timestamp_*, or a
//                  unit in brackets: "time (ms)", "t [us]"); a time column
//                  without a unit is an error, never a guess;
//            rates gx,gy,gz (also gyro_x, wx, ...) in rad/s, or with a unit
//                  suffix: gx_rad_s, gx_dps / gx_deg_s, "gx (deg/s)";
//            truth optional, all four of qw,qx,qy,qz (Hamilton, scalar
//                  first, body -> reference); a row of four nan is a gap.
//   euroc  EuRoC / ASL imu0/data.csv: "#timestamp [ns],w_RS_S_x [rad s^-1],
//          w_RS_S_y ..., w_RS_S_z ..., a_RS_S_x ...", integer nanoseconds.
//   xio    x-io Technologies: "Time (s),Gyroscope X (deg/s),Gyroscope Y
//          (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),...".
// Auto-detection: a first header field starting with "#timestamp" is euroc, a
// header with a "Gyroscope X" column is xio, anything else is csv.
//
// Every row must have exactly the header's number of fields, and every field
// the reader uses must be a finite number (truth may be nan, all four at
// once); anything else stops the stream with an error naming the file, line
// and column (1-based). A NUL byte anywhere in a row is an error (binary
// data, not text); a field quoted in a message is cut to its first 32
// characters. Nothing is ever skipped silently:
//   * a row identical to the previous one (same text: time and values) is a
//     duplicate (x-io short_walk.csv has 205): by default it is dropped and
//     counted in stats().duplicate_rows; DuplicatePolicy::error rejects it;
//   * a time equal to the previous one with different values (RepoIMU-style
//     recordings repeat a time with new truth) is an error by default;
//     RepeatedTimePolicy keeps the first row, the last, or their average,
//     counting the rows merged in stats().repeated_times;
//   * an earlier time is always an error (the trace is not a function of
//     time), and so is a time whose distance from the first one is not a
//     finite double (1e308 after -1e308);
//   * rows whose rates repeat the previous row's at a later time are normal
//     samples (counted in stats().repeated_rates: BROAD has ~150-200).
// Blank lines at the end of the file are ignored; a blank line followed by
// more data is an error. Lines may end in CRLF.
//
// Spacing: stats().spacing has the recording's own steps (min, median,
// max). With a gap threshold (set_gap_threshold_s, e.g. 10 x the median
// from a first pass), a longer step marks the sample after it after_gap and
// is counted in stats().gaps / gap_time_s.
//
// Streaming: one line is held at a time (two samples with keep-last or
// average), so memory does not grow with the trace. Times are returned
// relative to the first sample (start_time_s() is the first time as
// recorded, known once the first sample is read); integer nanosecond
// stamps are differenced in 64-bit integers (without overflow over the
// whole int64 range) before conversion, so EuRoC's 19-digit stamps keep
// their precision. The input is a regular file (open) or text in memory
// (open_buffer, e.g. for a fuzzer).
#pragma once

#include <cstdint>
#include <istream>
#include <memory>
#include <string>
#include <vector>

#include "sora/sim_io/spacing.hpp"
#include "sora/sim_io/trace.hpp"
#include "sora/status.hpp"

namespace sora::sim_io {

enum class TraceFormat : std::uint8_t { auto_detect, csv, euroc, xio };

/// "auto", "csv", "euroc", "xio".
const char* to_string(TraceFormat format);
/// Parses one of the names above. Returns false for anything else.
bool parse_trace_format(const std::string& name, TraceFormat& out);

enum class DuplicatePolicy : std::uint8_t {
  drop,   ///< drop and count rows identical to the previous one (default)
  error,  ///< a duplicated row is an error
};

/// What to do with a row whose time equals the previous row's while its
/// values differ (rows identical as text are DuplicatePolicy's).
enum class RepeatedTimePolicy : std::uint8_t {
  error,       ///< stop with an error naming the options below (default)
  keep_first,  ///< keep the first row of the time, drop the others
  keep_last,   ///< keep the last row of the time
  average,     ///< the mean rate; the normalised mean truth (signs aligned) of the rows with truth
};

/// "error", "first", "last", "average" (the names of --repeated-time).
const char* to_string(RepeatedTimePolicy policy);
/// Parses one of the names above. Returns false for anything else.
bool parse_repeated_time_policy(const std::string& name, RepeatedTimePolicy& out);

struct TraceStats {
  std::uint64_t data_rows = 0;       ///< rows read after the header
  std::uint64_t samples = 0;         ///< samples returned
  std::uint64_t duplicate_rows = 0;  ///< identical rows dropped (DuplicatePolicy::drop)
  std::uint64_t repeated_rates = 0;  ///< samples whose rates equal the previous one's
  std::uint64_t truth_samples = 0;   ///< samples with a valid truth quaternion
  std::uint64_t truth_gaps = 0;      ///< samples whose truth is nan
  std::uint64_t repeated_times =
      0;                    ///< rows merged into the previous row's time (RepeatedTimePolicy)
  std::uint64_t gaps = 0;   ///< steps longer than the gap threshold
  double gap_time_s = 0.0;  ///< their total length
  double min_dt_s = 0.0;    ///< smallest / largest step between samples
  double max_dt_s = 0.0;    ///< (0 before the second sample)
  SpacingStats spacing;     ///< every step between samples (median, ...)
  double max_abs_rate_rad_s = 0.0;  ///< largest |rate component| of any sample
};

class TraceReader final : public TraceSource {
 public:
  /// Opens `path` and reads its header. Returns ok; unavailable when the file
  /// cannot be opened; invalid_argument for something that is not a regular
  /// file (a directory, a pipe, a device: the message says which) or a
  /// header that does not fit the format (empty file, missing column,
  /// unknown unit, duplicated column). error() says why. A reader opens one
  /// trace: a second open() returns failed_precondition.
  [[nodiscard]] Status open(const std::string& path, TraceFormat format = TraceFormat::auto_detect,
                            DuplicatePolicy duplicates = DuplicatePolicy::drop,
                            RepeatedTimePolicy repeated = RepeatedTimePolicy::error);
  /// The same for a trace held in memory; `name` stands for the file in
  /// messages. Returns what open() returns, never unavailable.
  [[nodiscard]] Status open_buffer(const std::string& text, const std::string& name,
                                   TraceFormat format = TraceFormat::auto_detect,
                                   DuplicatePolicy duplicates = DuplicatePolicy::drop,
                                   RepeatedTimePolicy repeated = RepeatedTimePolicy::error);

  /// Steps longer than this (s) are gaps (TraceSample::after_gap, counted in
  /// stats()); 0 (default) or anything not finite and > 0: no gaps. Set it
  /// before the first next().
  void set_gap_threshold_s(double threshold_s) { gap_threshold_s_ = threshold_s; }

  TraceRead next(TraceSample& out) override;
  const TraceError& error() const override { return error_; }
  bool has_truth_columns() const override { return truth_col_[0] >= 0; }
  double start_time_s() const override { return start_time_s_; }
  TraceError where() const override { return {path_, returned_line_, 0, ""}; }
  /// The time column, or the first rate column (gx): 0 before open().
  std::uint32_t column_of(TraceField field) const override {
    const int col = field == TraceField::time ? time_col_ : rate_col_[0];
    return col >= 0 ? static_cast<std::uint32_t>(col + 1) : 0;
  }
  double progress() const override;
  std::string description() const override;

  /// The format in use (never auto_detect after a successful open()).
  TraceFormat format() const { return format_; }
  const TraceStats& stats() const { return stats_; }
  /// The time column's header text (e.g. "t_s") and its unit in seconds.
  const std::string& time_column() const { return time_header_; }
  double time_unit_s() const;

 private:
  enum class TimeUnit : std::uint8_t { s, ms, us, ns };

  Status fail_header(std::uint32_t column, const std::string& message);
  TraceRead fail_row(std::uint32_t column, const std::string& message);
  Status start(TraceFormat format, DuplicatePolicy duplicates, RepeatedTimePolicy repeated);
  Status parse_header(const std::string& line);
  TraceRead read_row(TraceSample& row);
  TraceRead parse_row(TraceSample& out);
  void accept(TraceSample& row);
  void merge(const TraceSample& row);
  void emit(TraceSample& out);
  void average_pending();
  void count_returned(const TraceSample& s, std::uint64_t line);

  std::string path_;
  std::unique_ptr<std::istream> in_;
  std::uint64_t file_bytes_ = 0;
  std::uint64_t bytes_read_ = 0;
  TraceFormat format_ = TraceFormat::auto_detect;
  DuplicatePolicy duplicates_ = DuplicatePolicy::drop;
  RepeatedTimePolicy repeated_ = RepeatedTimePolicy::error;
  double gap_threshold_s_ = 0.0;
  TraceError error_;
  TraceStats stats_;
  bool failed_ = false;

  // Layout from the header.
  std::size_t columns_ = 0;
  int time_col_ = -1;
  std::string time_header_;
  TimeUnit time_unit_ = TimeUnit::s;
  int rate_col_[3] = {-1, -1, -1};
  double rate_scale_[3] = {1.0, 1.0, 1.0};  // to rad/s
  int truth_col_[4] = {-1, -1, -1, -1};

  // Streaming state.
  std::uint64_t line_no_ = 0;
  std::string line_;
  std::string previous_line_;
  std::vector<std::string> fields_;  // reused: no allocation per row once warm
  bool have_first_ = false;
  bool first_is_integer_ns_ = false;
  std::int64_t first_ns_ = 0;
  double first_time_native_ = 0.0;
  double start_time_s_ = 0.0;
  double previous_t_s_ = 0.0;
  Vec3d previous_rate_{};
  std::uint64_t returned_line_ = 0;
  std::uint64_t emitted_ =
      0;  // samples returned so far  // line of the last sample returned (where())
  // keep_last / average: the sample of the current time, returned once a
  // later time (or the end) shows it is complete.
  bool have_pending_ = false;
  TraceSample pending_{};
  std::uint64_t pending_line_ = 0;
  std::uint64_t pending_rows_ = 0;  // rows merged into pending_ (average)
  std::uint64_t pending_truths_ = 0;
  Vec3d rate_sum_{};
  Quatd truth_sum_{};
  TraceSample row_{};
};

}  // namespace sora::sim_io
