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
// and column (1-based). Nothing is ever skipped silently:
//   * a row identical to the previous one (same text: time and values) is a
//     duplicate (x-io short_walk.csv has 205): by default it is dropped and
//     counted in stats().duplicate_rows; DuplicatePolicy::error rejects it;
//   * a time equal to the previous one with different values, or an earlier
//     time, is an error (the trace is not a function of time);
//   * rows whose rates repeat the previous row's at a later time are normal
//     samples (counted in stats().repeated_rates: BROAD has ~150-200).
// Blank lines at the end of the file are ignored; a blank line followed by
// more data is an error. Lines may end in CRLF.
//
// Streaming: one line is held at a time, so memory does not grow with the
// trace. Times are returned relative to the first sample (start_time_s() is
// the first time as recorded); integer nanosecond stamps are differenced in
// 64-bit integers before conversion, so EuRoC's 19-digit stamps keep their
// precision.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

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

struct TraceStats {
  std::uint64_t data_rows = 0;       ///< rows read after the header
  std::uint64_t samples = 0;         ///< samples returned
  std::uint64_t duplicate_rows = 0;  ///< identical rows dropped (DuplicatePolicy::drop)
  std::uint64_t repeated_rates = 0;  ///< samples whose rates equal the previous one's
  std::uint64_t truth_samples = 0;   ///< samples with a valid truth quaternion
  std::uint64_t truth_gaps = 0;      ///< samples whose truth is nan
  double min_dt_s = 0.0;             ///< smallest / largest step between samples
  double max_dt_s = 0.0;             ///< (0 before the second sample)
};

class TraceReader final : public TraceSource {
 public:
  /// Opens `path` and reads its header. Returns ok; unavailable when the file
  /// cannot be opened; invalid_argument for a header that does not fit the
  /// format (empty file, missing column, unknown unit, duplicated column).
  /// error() says why. A reader opens one trace: a second open() returns
  /// failed_precondition.
  [[nodiscard]] Status open(const std::string& path, TraceFormat format = TraceFormat::auto_detect,
                            DuplicatePolicy duplicates = DuplicatePolicy::drop);

  ReadResult next(TraceSample& out) override;
  const TraceError& error() const override { return error_; }
  bool has_truth_columns() const override { return truth_col_[0] >= 0; }
  double start_time_s() const override { return start_time_s_; }
  double progress() const override;
  std::string description() const override;

  /// The format in use (never auto_detect after a successful open()).
  TraceFormat format() const { return format_; }
  const TraceStats& stats() const { return stats_; }

 private:
  enum class TimeUnit : std::uint8_t { s, ms, us, ns };

  Status fail_header(std::uint32_t column, const std::string& message);
  ReadResult fail_row(std::uint32_t column, const std::string& message);
  Status parse_header(const std::string& line);
  ReadResult parse_row(TraceSample& out);

  std::string path_;
  std::ifstream in_;
  std::uint64_t file_bytes_ = 0;
  std::uint64_t bytes_read_ = 0;
  TraceFormat format_ = TraceFormat::auto_detect;
  DuplicatePolicy duplicates_ = DuplicatePolicy::drop;
  TraceError error_;
  TraceStats stats_;
  bool failed_ = false;

  // Layout from the header.
  std::size_t columns_ = 0;
  int time_col_ = -1;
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
};

}  // namespace sora::sim_io
