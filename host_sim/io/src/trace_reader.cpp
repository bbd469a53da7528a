// SPDX-License-Identifier: MIT
#include "sora/sim_io/trace_reader.hpp"

#include <sys/stat.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <system_error>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace sora::sim_io {

namespace {

constexpr double deg_to_rad = 3.14159265358979323846 / 180.0;

std::string lower(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

// A field as quoted in a message: at most 32 characters, so a 10 MB field
// does not become a 10 MB message.
std::string shown(const std::string& field) {
  constexpr std::size_t max_chars = 32;
  if (field.size() <= max_chars) return field;
  return field.substr(0, max_chars) + "... (" + std::to_string(field.size()) + " characters)";
}

bool is_space(char c) {
  return c == ' ' || c == '\t';
}

std::string trim(const std::string& s) {
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

bool is_blank(const std::string& s) {
  for (const char c : s) {
    if (!is_space(c)) return false;
  }
  return true;
}

// Splits `line` at commas into `fields` (reusing its strings), each trimmed.
void split(const std::string& line, std::vector<std::string>& fields, std::size_t& count) {
  count = 0;
  std::size_t start = 0;
  while (true) {
    std::size_t end = line.find(',', start);
    const bool last = end == std::string::npos;
    if (last) end = line.size();
    std::size_t b = start;
    std::size_t e = end;
    while (b < e && is_space(line[b])) ++b;
    while (e > b && is_space(line[e - 1])) --e;
    if (count == fields.size()) fields.emplace_back();
    fields[count].assign(line, b, e - b);
    ++count;
    if (last) break;
    start = end + 1;
  }
}

// What follows a column's base name: "" (no unit), "_unit", " (unit)",
// "(unit)", " [unit]", "[unit]". Returns false when `rest` is not a unit
// suffix at all (the column is some other column, e.g. "gxyz").
bool unit_suffix(const std::string& rest, std::string& unit) {
  unit.clear();
  if (rest.empty()) return true;
  if (rest[0] == '_') {
    unit = rest.substr(1);
    return true;
  }
  std::string r = rest;
  if (r[0] == ' ') r = trim(r);
  if (r.empty()) return true;
  const char open = r[0];
  const char close = open == '(' ? ')' : (open == '[' ? ']' : '\0');
  if (close == '\0' || rest[0] == '_') return false;
  if (r.back() != close) {
    unit = r;  // unbalanced: reported as an unknown unit
    return true;
  }
  unit = trim(r.substr(1, r.size() - 2));
  return true;
}

// Matches `name` (lower case) against base names; on a match sets `unit` to
// its unit suffix. The longest matching base wins ("timestamp" over "t").
bool match_base(const std::string& name, const std::vector<std::string>& bases, std::string& unit) {
  bool found = false;
  std::size_t best = 0;
  for (const std::string& base : bases) {
    if (name.compare(0, base.size(), base) != 0 || base.size() < best) continue;
    std::string u;
    if (!unit_suffix(name.substr(base.size()), u)) continue;
    found = true;
    best = base.size();
    unit = u;
  }
  return found;
}

struct Layout {
  std::vector<std::string> time_bases;
  std::vector<std::string> rate_bases[3];
  const char* example;  // shown in "missing column" messages
};

Layout layout_of(TraceFormat format) {
  Layout l;
  const char axes[3] = {'x', 'y', 'z'};
  switch (format) {
    case TraceFormat::euroc:
      l.time_bases = {"#timestamp"};
      for (int a = 0; a < 3; ++a) l.rate_bases[a] = {std::string("w_rs_s_") + axes[a]};
      l.example = "#timestamp [ns],w_RS_S_x [rad s^-1],...";
      break;
    case TraceFormat::xio:
      l.time_bases = {"time"};
      for (int a = 0; a < 3; ++a) l.rate_bases[a] = {std::string("gyroscope ") + axes[a]};
      l.example = "Time (s),Gyroscope X (deg/s),...";
      break;
    default:
      l.time_bases = {"t", "time", "timestamp"};
      for (int a = 0; a < 3; ++a) {
        const std::string ax(1, axes[a]);
        l.rate_bases[a] = {"g" + ax, "gyro_" + ax, "gyr_" + ax, "w" + ax, "omega_" + ax};
      }
      l.example = "t_s,gx,gy,gz[,qw,qx,qy,qz]";
      break;
  }
  return l;
}

// Parses a whole field as a double. Returns false (and a message) for an
// empty field or trailing garbage.
bool parse_double(const std::string& field, double& value, std::string& why) {
  if (field.empty()) {
    why = "empty field";
    return false;
  }
  // std::from_chars first: correctly rounded like glibc's strtod, so the
  // value is the same, but it is locale-free and several times faster
  // (strtod was most of a replay's time). It does not take a leading '+',
  // hex floats or out-of-range values: those go to strtod, so the accepted
  // syntax is exactly strtod's.
  const char* first = field.data();
  const char* last = first + field.size();
  if (*first == '+' && field.size() > 1 && field[1] != '-' && field[1] != '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc() && ptr == last) return true;
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  value = std::strtod(begin, &end);
  if (end == begin || *end != '\0') {
    why = "not a number: '" + shown(field) + "'";
    return false;
  }
  return true;
}

bool parse_int64(const std::string& field, std::int64_t& value) {
  if (field.empty()) return false;
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(begin, &end, 10);
  if (end == begin || *end != '\0' || errno == ERANGE) return false;
  value = static_cast<std::int64_t>(v);
  return true;
}

std::string format_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::string TraceError::to_string() const {
  std::string s = file.empty() ? std::string("<trace>") : file;
  if (line != 0) s += ":" + std::to_string(line);
  if (line != 0 && column != 0) s += ":" + std::to_string(column);
  return s + ": " + message;
}

const char* to_string(TraceFormat format) {
  switch (format) {
    case TraceFormat::auto_detect:
      return "auto";
    case TraceFormat::csv:
      return "csv";
    case TraceFormat::euroc:
      return "euroc";
    case TraceFormat::xio:
      return "xio";
  }
  return "unknown";
}

bool parse_trace_format(const std::string& name, TraceFormat& out) {
  for (const TraceFormat f :
       {TraceFormat::auto_detect, TraceFormat::csv, TraceFormat::euroc, TraceFormat::xio}) {
    if (name == to_string(f)) {
      out = f;
      return true;
    }
  }
  return false;
}

const char* to_string(RepeatedTimePolicy policy) {
  switch (policy) {
    case RepeatedTimePolicy::error:
      return "error";
    case RepeatedTimePolicy::keep_first:
      return "first";
    case RepeatedTimePolicy::keep_last:
      return "last";
    case RepeatedTimePolicy::average:
      return "average";
  }
  return "unknown";
}

bool parse_repeated_time_policy(const std::string& name, RepeatedTimePolicy& out) {
  for (const RepeatedTimePolicy p : {RepeatedTimePolicy::error, RepeatedTimePolicy::keep_first,
                                     RepeatedTimePolicy::keep_last, RepeatedTimePolicy::average}) {
    if (name == to_string(p)) {
      out = p;
      return true;
    }
  }
  return false;
}

double TraceReader::time_unit_s() const {
  switch (time_unit_) {
    case TimeUnit::s:
      return 1.0;
    case TimeUnit::ms:
      return 1e-3;
    case TimeUnit::us:
      return 1e-6;
    case TimeUnit::ns:
      return 1e-9;
  }
  return 1.0;
}

Status TraceReader::fail_header(std::uint32_t column, const std::string& message) {
  error_ = {path_, line_no_, column, message};
  failed_ = true;
  return Status::invalid_argument;
}

TraceRead TraceReader::fail_row(std::uint32_t column, const std::string& message) {
  error_ = {path_, line_no_, column, message};
  failed_ = true;
  return TraceRead::error;
}

Status TraceReader::open(const std::string& path, TraceFormat format, DuplicatePolicy duplicates,
                         RepeatedTimePolicy repeated) {
  if (in_ || failed_) {
    error_ = {path, 0, 0, "a TraceReader opens one trace only"};
    return Status::failed_precondition;
  }
  path_ = path;
  // What the path is, before opening it: a directory opens as an empty
  // stream, and a pipe or device cannot be read twice (sora-sim reads a
  // trace once to measure it, once to replay it).
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    const char* what = S_ISDIR(st.st_mode)    ? "a directory"
                       : S_ISFIFO(st.st_mode) ? "a pipe (FIFO)"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                                              : "not a regular file";
    error_ = {path_, 0, 0,
              std::string("is ") + what +
                  ", not a trace file (a trace is read from a regular file; save it to one first)"};
    failed_ = true;
    return Status::invalid_argument;
  }
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) {
    error_ = {path_, 0, 0, std::string("cannot open: ") + std::strerror(errno)};
    failed_ = true;
    return Status::unavailable;
  }
  file->seekg(0, std::ios::end);
  const std::streamoff size = file->tellg();
  file_bytes_ = size > 0 ? static_cast<std::uint64_t>(size) : 0;
  file->seekg(0, std::ios::beg);
  in_ = std::move(file);
  return start(format, duplicates, repeated);
}

Status TraceReader::open_buffer(const std::string& text, const std::string& name,
                                TraceFormat format, DuplicatePolicy duplicates,
                                RepeatedTimePolicy repeated) {
  if (in_ || failed_) {
    error_ = {name, 0, 0, "a TraceReader opens one trace only"};
    return Status::failed_precondition;
  }
  path_ = name;
  file_bytes_ = text.size();
  in_ = std::make_unique<std::istringstream>(text, std::ios::binary);
  return start(format, duplicates, repeated);
}

Status TraceReader::start(TraceFormat format, DuplicatePolicy duplicates,
                          RepeatedTimePolicy repeated) {
  duplicates_ = duplicates;
  repeated_ = repeated;
  line_no_ = 1;
  if (!std::getline(*in_, line_)) return fail_header(0, "empty file: no header line");
  bytes_read_ = line_.size() + 1;
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();
  if (line_.compare(0, 3, "\xEF\xBB\xBF") == 0) line_.erase(0, 3);  // UTF-8 byte order mark
  if (line_.find('\0') != std::string::npos) {
    return fail_header(0, "NUL byte in the header (binary data, not a text trace)");
  }
  if (is_blank(line_)) return fail_header(0, "empty header line");

  format_ = format;
  if (format_ == TraceFormat::auto_detect) {
    const std::string l = lower(line_);
    if (l.compare(0, 10, "#timestamp") == 0) {
      format_ = TraceFormat::euroc;
    } else if (l.find("gyroscope x") != std::string::npos) {
      format_ = TraceFormat::xio;
    } else {
      format_ = TraceFormat::csv;
    }
  }
  return parse_header(line_);
}

Status TraceReader::parse_header(const std::string& line) {
  std::size_t count = 0;
  split(line, fields_, count);
  columns_ = count;
  const Layout layout = layout_of(format_);
  const char* axis_names[3] = {"x", "y", "z"};
  const char* truth_names[4] = {"qw", "qx", "qy", "qz"};

  for (std::size_t i = 0; i < count; ++i) {
    const auto column = static_cast<std::uint32_t>(i + 1);
    const std::string name = lower(fields_[i]);
    const int col = static_cast<int>(i);
    std::string unit;
    if (name.empty()) continue;  // unnamed extra column: ignored like any other
    if (match_base(name, layout.time_bases, unit)) {
      if (time_col_ >= 0)
        return fail_header(column, "second time column '" + shown(fields_[i]) + "'");
      if (unit == "s") {
        time_unit_ = TimeUnit::s;
      } else if (unit == "ms") {
        time_unit_ = TimeUnit::ms;
      } else if (unit == "us" || unit == "\xC2\xB5s" || unit == "\xCE\xBCs") {
        time_unit_ = TimeUnit::us;
      } else if (unit == "ns") {
        time_unit_ = TimeUnit::ns;
      } else if (unit.empty()) {
        return fail_header(column, "time column '" + shown(fields_[i]) +
                                       "' has no unit (name it e.g. t_s, t_ms, t_us or t_ns)");
      } else {
        return fail_header(column, "time column '" + shown(fields_[i]) + "': unknown unit '" +
                                       shown(unit) + "' (known: s, ms, us, ns)");
      }
      time_col_ = col;
      time_header_ = fields_[i];
      continue;
    }
    bool matched = false;
    for (int a = 0; a < 3 && !matched; ++a) {
      if (!match_base(name, layout.rate_bases[a], unit)) continue;
      matched = true;
      if (rate_col_[a] >= 0)
        return fail_header(column, "second rate column '" + shown(fields_[i]) + "'");
      double scale = 0.0;
      if (unit.empty() || unit == "rad_s" || unit == "rad/s" || unit == "rads" ||
          unit == "rad s^-1") {
        scale = 1.0;
      } else if (unit == "dps" || unit == "deg_s" || unit == "deg/s" || unit == "\xC2\xB0/s") {
        scale = deg_to_rad;
      } else {
        return fail_header(column, "rate column '" + shown(fields_[i]) + "': unknown unit '" +
                                       shown(unit) + "' (known: rad/s, deg/s)");
      }
      rate_col_[a] = col;
      rate_scale_[a] = scale;
    }
    if (matched) continue;
    for (int j = 0; j < 4; ++j) {
      if (name != truth_names[j]) continue;
      if (truth_col_[j] >= 0)
        return fail_header(column, "second truth column '" + shown(fields_[i]) + "'");
      truth_col_[j] = col;
    }
  }

  const std::string fmt = to_string(format_);
  if (time_col_ < 0) {
    return fail_header(0, "missing column: time (" + fmt + " layout: " + layout.example + ")");
  }
  for (int a = 0; a < 3; ++a) {
    if (rate_col_[a] < 0) {
      return fail_header(0, std::string("missing column: rate about ") + axis_names[a] + " (" +
                                fmt + " layout: " + layout.example + ")");
    }
  }
  const int truth_present =
      (truth_col_[0] >= 0) + (truth_col_[1] >= 0) + (truth_col_[2] >= 0) + (truth_col_[3] >= 0);
  if (truth_present != 0 && truth_present != 4) {
    for (int j = 0; j < 4; ++j) {
      if (truth_col_[j] < 0) {
        return fail_header(0, std::string("missing column: ") + truth_names[j] +
                                  " (truth needs all of qw,qx,qy,qz)");
      }
    }
  }
  return Status::ok;
}

TraceRead TraceReader::read_row(TraceSample& row) {
  std::uint64_t blank_line = 0;
  while (true) {
    if (!std::getline(*in_, line_)) return TraceRead::end_of_trace;
    ++line_no_;
    bytes_read_ += line_.size() + 1;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (is_blank(line_)) {
      if (blank_line == 0) blank_line = line_no_;
      continue;
    }
    if (blank_line != 0) {
      line_no_ = blank_line;
      return fail_row(1, "empty line inside the data");
    }
    const std::size_t nul = line_.find('\0');
    if (nul != std::string::npos) {
      std::uint32_t column = 1;
      for (std::size_t i = 0; i < nul; ++i) column += line_[i] == ',' ? 1u : 0u;
      return fail_row(column, "NUL byte in the field (binary data, not a text trace)");
    }
    ++stats_.data_rows;
    if (have_first_ && line_ == previous_line_) {
      if (duplicates_ == DuplicatePolicy::error) {
        return fail_row(1, "duplicated row (same time and values as the previous row)");
      }
      ++stats_.duplicate_rows;
      continue;
    }
    const TraceRead r = parse_row(row);
    if (r == TraceRead::sample) previous_line_.swap(line_);
    return r;
  }
}

TraceRead TraceReader::next(TraceSample& out) {
  if (failed_) return TraceRead::error;
  if (!in_) return fail_row(0, "trace not opened");
  const bool lookahead =
      repeated_ == RepeatedTimePolicy::keep_last || repeated_ == RepeatedTimePolicy::average;
  // With the default policy a row is parsed straight into `out` (no copy:
  // the reader is the bottleneck of a replay from a file); the others parse
  // into row, since a row they drop or merge must not reach `out`.
  const bool direct = repeated_ == RepeatedTimePolicy::error;
  TraceSample& row = direct ? out : row_;
  while (true) {
    const TraceRead r = read_row(row);
    if (r == TraceRead::error) return r;
    if (r == TraceRead::end_of_trace) {
      if (have_pending_) {
        have_pending_ = false;
        emit(out);
        return TraceRead::sample;
      }
      if (stats_.samples == 0) {
        line_no_ = 2;  // where the first row should have been
        return fail_row(0, "no data: the trace has a header and no rows");
      }
      return TraceRead::end_of_trace;
    }
    const auto time_column = static_cast<std::uint32_t>(time_col_ + 1);
    if (stats_.samples != 0) {
      const double dt = row.t_s - previous_t_s_;
      if (dt < 0.0) {
        return fail_row(time_column, "time goes backwards: " + format_double(row.t_s) +
                                         " s since the start, after " +
                                         format_double(previous_t_s_) + " s");
      }
      if (dt == 0.0) {
        if (repeated_ == RepeatedTimePolicy::error) {
          return fail_row(time_column,
                          "time does not advance (same time as the previous row, different "
                          "values); --repeated-time first|last|average keeps the first row, the "
                          "last, or their mean");
        }
        ++stats_.repeated_times;
        if (lookahead) merge(row);
        continue;  // keep_first: the row is dropped, counted
      }
    }
    accept(row);
    if (!lookahead) {
      if (!direct) out = row;
      count_returned(out, line_no_);
      return TraceRead::sample;
    }
    const bool had = have_pending_;
    if (had) emit(out);  // the previous time is complete: no more rows for it
    pending_ = row;
    pending_line_ = line_no_;
    pending_rows_ = 1;
    pending_truths_ = row.has_truth ? 1 : 0;
    rate_sum_ = row.rate_rad_s;
    truth_sum_ = row.has_truth ? row.truth : Quatd{0.0, 0.0, 0.0, 0.0};
    have_pending_ = true;
    if (!had) continue;
    return TraceRead::sample;
  }
}

// A row with a new time: spacing, gaps and order state (the values may still
// change by merging, with keep_last / average).
void TraceReader::accept(TraceSample& row) {
  row.after_gap = false;
  if (stats_.samples != 0) {
    const double dt = row.t_s - previous_t_s_;
    if (stats_.samples == 1 || dt < stats_.min_dt_s) stats_.min_dt_s = dt;
    if (dt > stats_.max_dt_s) stats_.max_dt_s = dt;
    stats_.spacing.add(dt);
    if (gap_threshold_s_ > 0.0 && dt > gap_threshold_s_) {
      row.after_gap = true;
      ++stats_.gaps;
      stats_.gap_time_s += dt;
    }
  }
  previous_t_s_ = row.t_s;
  ++stats_.samples;
}

// Another row at pending_'s time.
void TraceReader::merge(const TraceSample& row) {
  const bool after_gap = pending_.after_gap;
  if (repeated_ == RepeatedTimePolicy::keep_last) {
    pending_ = row;
  } else {
    ++pending_rows_;
    rate_sum_ = rate_sum_ + row.rate_rad_s;
    if (row.has_truth) {
      // Signs aligned with the first truth of the time: q and -q are one
      // attitude, and their plain sum would cancel.
      const Quatd& ref = pending_truths_ != 0 ? truth_sum_ : row.truth;
      const double sign = dot(ref, row.truth) < 0.0 ? -1.0 : 1.0;
      truth_sum_ = {truth_sum_.w + sign * row.truth.w, truth_sum_.x + sign * row.truth.x,
                    truth_sum_.y + sign * row.truth.y, truth_sum_.z + sign * row.truth.z};
      ++pending_truths_;
    }
  }
  pending_.after_gap = after_gap;
  pending_line_ = line_no_;
}

// Returns pending_ (averaged where asked) as the next sample.
void TraceReader::emit(TraceSample& out) {
  average_pending();
  out = pending_;
  count_returned(out, pending_line_);
}

void TraceReader::average_pending() {
  if (repeated_ == RepeatedTimePolicy::average && pending_rows_ > 1) {
    pending_.rate_rad_s = (1.0 / static_cast<double>(pending_rows_)) * rate_sum_;
    pending_.has_truth = pending_truths_ != 0;
    if (pending_.has_truth) {
      const Quatd& q = truth_sum_;
      const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
      pending_.truth = {q.w / n, q.x / n, q.y / n, q.z / n};
    } else {
      pending_.truth = Quatd::identity();
    }
  }
}

// Stats of a sample about to be returned from `line`.
void TraceReader::count_returned(const TraceSample& s, std::uint64_t line) {
  if (emitted_ != 0 && s.rate_rad_s == previous_rate_) ++stats_.repeated_rates;
  ++emitted_;
  previous_rate_ = s.rate_rad_s;
  for (int a = 0; a < 3; ++a) {
    const double m = std::fabs(s.rate_rad_s[a]);
    if (m > stats_.max_abs_rate_rad_s) stats_.max_abs_rate_rad_s = m;
  }
  if (truth_col_[0] >= 0) {
    if (s.has_truth) {
      ++stats_.truth_samples;
    } else {
      ++stats_.truth_gaps;
    }
  }
  returned_line_ = line;
}

TraceRead TraceReader::parse_row(TraceSample& out) {
  std::size_t count = 0;
  split(line_, fields_, count);
  if (count != columns_) {
    const auto column = static_cast<std::uint32_t>((count < columns_ ? count : columns_) + 1);
    return fail_row(column, "row has " + std::to_string(count) + " fields, the header has " +
                                std::to_string(columns_));
  }
  std::string why;
  auto column_of = [](int col) { return static_cast<std::uint32_t>(col + 1); };

  // Time, relative to the first sample.
  const auto tc = static_cast<std::size_t>(time_col_);
  double t_s = 0.0;
  std::int64_t ns = 0;
  if (time_unit_ == TimeUnit::ns && parse_int64(fields_[tc], ns) &&
      (!have_first_ || first_is_integer_ns_)) {
    if (!have_first_) {
      first_is_integer_ns_ = true;
      first_ns_ = ns;
      start_time_s_ = static_cast<double>(ns) * 1e-9;
    }
    // ns - first_ns_ overflows int64 for stamps far apart (+-9.2e18): the
    // magnitude, in wrapping unsigned arithmetic, is exact for any pair.
    const bool back = ns < first_ns_;
    const std::uint64_t mag =
        back ? static_cast<std::uint64_t>(first_ns_) - static_cast<std::uint64_t>(ns)
             : static_cast<std::uint64_t>(ns) - static_cast<std::uint64_t>(first_ns_);
    t_s = (back ? -1.0 : 1.0) * (static_cast<double>(mag) / 1e9);  // one correctly rounded step
  } else {
    double v = 0.0;
    if (!parse_double(fields_[tc], v, why)) return fail_row(column_of(time_col_), why);
    if (!std::isfinite(v)) return fail_row(column_of(time_col_), "time is not finite");
    const double unit_s = time_unit_s();
    if (!have_first_) {
      first_time_native_ = v;
      start_time_s_ = v * unit_s;
    }
    if (first_is_integer_ns_) {
      t_s = (v - static_cast<double>(first_ns_)) * unit_s;
    } else {
      t_s = (v - first_time_native_) * unit_s;
    }
  }
  if (!std::isfinite(t_s)) {
    return fail_row(column_of(time_col_), "time since the first sample is not a finite number ('" +
                                              shown(fields_[tc]) + "')");
  }

  Vec3d rate{};
  for (int a = 0; a < 3; ++a) {
    double v = 0.0;
    const auto c = static_cast<std::size_t>(rate_col_[a]);
    if (!parse_double(fields_[c], v, why)) return fail_row(column_of(rate_col_[a]), why);
    if (!std::isfinite(v) || !std::isfinite(v * rate_scale_[a])) {
      return fail_row(column_of(rate_col_[a]),
                      "rate is not a finite number: '" + shown(fields_[c]) + "'");
    }
    rate[a] = v * rate_scale_[a];
  }

  bool has_truth = false;
  Quatd truth{};
  if (truth_col_[0] >= 0) {
    double q[4] = {};
    int nans = 0;
    for (int j = 0; j < 4; ++j) {
      const auto c = static_cast<std::size_t>(truth_col_[j]);
      if (!parse_double(fields_[c], q[j], why)) return fail_row(column_of(truth_col_[j]), why);
      if (std::isnan(q[j])) {
        ++nans;
      } else if (!std::isfinite(q[j])) {
        return fail_row(column_of(truth_col_[j]), "truth is infinite");
      }
    }
    if (nans != 0 && nans != 4) {
      for (int j = 0; j < 4; ++j) {
        if (!std::isnan(q[j])) continue;
        return fail_row(column_of(truth_col_[j]),
                        "truth partly nan (a gap must have all four components nan)");
      }
    }
    if (nans == 0) {
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      // Printed truth is unit to its printed digits; far from 1 means the
      // columns are not a quaternion (wrong layout), not rounding.
      if (!(n > 0.99 && n < 1.01)) {
        return fail_row(column_of(truth_col_[0]),
                        "truth quaternion is not unit (|q| = " + format_double(n) + ")");
      }
      truth = {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
      has_truth = true;
    }
  }

  have_first_ = true;
  out.t_s = t_s;
  out.rate_rad_s = rate;
  out.has_truth = has_truth;
  out.truth = has_truth ? truth : Quatd::identity();
  out.after_gap = false;
  return TraceRead::sample;
}

double TraceReader::progress() const {
  if (file_bytes_ == 0) return -1.0;
  const double f = static_cast<double>(bytes_read_) / static_cast<double>(file_bytes_);
  return f < 1.0 ? f : 1.0;
}

std::string TraceReader::description() const {
  return path_ + " (" + to_string(format_) + ")";
}

}  // namespace sora::sim_io
