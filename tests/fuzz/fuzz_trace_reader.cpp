// SPDX-License-Identifier: MIT
// Fuzz target: the trace readers (host_sim/io, sora/sim_io/trace_reader.hpp)
// and the resampler behind them.
//
// Input: one byte choosing the layout (auto, csv, euroc, xio), the duplicate
// policy and the resampler's rate; the rest is the file's text, written to
// a private temporary file and opened like any trace.
//
// Properties (trace_reader.hpp's promises):
//   * open() returns ok or invalid_argument, with a message on failure;
//   * the stream ends (end_of_trace or error) within one call per line, and
//     an error names a line; nothing is accepted silently: every sample
//     has a finite, increasing time from 0 and finite rates, truth is unit;
//   * stats add up: samples returned == stats().samples, data rows cover
//     samples + dropped duplicates;
//   * a NUL byte never ends a field early: with each NUL replaced by a
//     character that is never part of a number ('?') the reader gives the
//     same samples and outcome, or the NUL text is refused with an error
//     after a prefix of those samples;
//   * the resampler over the same file gives finite samples inside the
//     source's time span, increasing, and stops with the source.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "sora/sim_io/replay.hpp"
#include "sora/sim_io/trace_reader.hpp"

namespace {

using sora::Status;
using sora::sim_io::DuplicatePolicy;
using sora::sim_io::TraceFormat;
using sora::sim_io::TraceRead;
using sora::sim_io::TraceReader;
using sora::sim_io::TraceSample;

// The reader divides truth by its norm (trace_reader.cpp): unit to a few eps.
constexpr double kTruthUnitTol = 1e-12;
// Resampled samples past the source's last time: none (t <= b.t_s is the
// loop's exit condition); a relative 1e-12 absorbs t0 + n / odr rounding.
constexpr double kResampleTimeTol = 1e-12;
// Outputs of the resampler looked at per input (a long trace at a high rate
// is legitimately long; the property is about the samples, not their number).
constexpr int kMaxResampled = 4096;

/// A private temporary file, made once per process.
const std::string& temp_path() {
  static const std::string path = [] {
    char name[] = "/tmp/sora_fuzz_trace_XXXXXX";
    const int fd = mkstemp(name);
    if (fd < 0) {
      std::perror("mkstemp");
      std::abort();
    }
    close(fd);
    std::atexit([] { std::remove(temp_path().c_str()); });
    return std::string(name);
  }();
  return path;
}

void write_file(const std::string& text) {
  std::FILE* f = std::fopen(temp_path().c_str(), "wb");
  SORA_FUZZ_CHECK(f != nullptr);
  SORA_FUZZ_CHECK(std::fwrite(text.data(), 1, text.size(), f) == text.size());
  SORA_FUZZ_CHECK(std::fclose(f) == 0);
}

struct Outcome {
  bool opened = false;
  TraceRead last = TraceRead::end_of_trace;
  std::vector<TraceSample> samples;
};

bool finite3(const sora::Vec3<double>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

Outcome read_all(const std::string& text, TraceFormat format, DuplicatePolicy dups) {
  write_file(text);
  std::size_t lines = 1;
  for (const char c : text) lines += c == '\n' ? 1u : 0u;

  Outcome out;
  TraceReader reader;
  const Status s = reader.open(temp_path(), format, dups);
  SORA_FUZZ_CHECK(s == Status::ok || s == Status::invalid_argument);
  if (s != Status::ok) {
    SORA_FUZZ_CHECK(!reader.error().message.empty());
    return out;
  }
  out.opened = true;
  SORA_FUZZ_CHECK(reader.format() != TraceFormat::auto_detect);
  SORA_FUZZ_CHECK(reader.open(temp_path(), format, dups) == Status::failed_precondition);

  double previous_t = -1.0;
  std::size_t calls = 0;
  for (;;) {
    // Every sample consumes at least one line after the header.
    SORA_FUZZ_CHECK(++calls <= lines + 1);
    TraceSample sample;
    const TraceRead r = reader.next(sample);
    SORA_FUZZ_CHECK(r == TraceRead::sample || r == TraceRead::end_of_trace ||
                    r == TraceRead::error);
    if (r != TraceRead::sample) {
      out.last = r;
      if (r == TraceRead::error) {
        SORA_FUZZ_CHECK(!reader.error().message.empty());
        SORA_FUZZ_CHECK(reader.error().line >= 1);
      }
      // A stopped stream stays stopped.
      TraceSample again;
      const TraceRead r2 = reader.next(again);
      SORA_FUZZ_CHECK(r2 == r || r2 == TraceRead::end_of_trace || r2 == TraceRead::error);
      SORA_FUZZ_CHECK(r2 != TraceRead::sample);
      break;
    }
    SORA_FUZZ_CHECK(std::isfinite(sample.t_s));
    SORA_FUZZ_CHECK(out.samples.empty() ? sample.t_s == 0.0 : sample.t_s > previous_t);
    SORA_FUZZ_CHECK(finite3(sample.rate_rad_s));
    if (sample.has_truth) {
      const auto& q = sample.truth;
      const double n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
      SORA_FUZZ_CHECK(std::fabs(n2 - 1.0) <= kTruthUnitTol);
    }
    SORA_FUZZ_CHECK(!sample.has_truth || reader.has_truth_columns());
    previous_t = sample.t_s;
    out.samples.push_back(sample);
  }
  const auto& st = reader.stats();
  SORA_FUZZ_CHECK(st.samples == out.samples.size());
  SORA_FUZZ_CHECK(st.data_rows >= st.samples + st.duplicate_rows);
  SORA_FUZZ_CHECK(st.truth_samples + st.truth_gaps ==
                  (reader.has_truth_columns() ? st.samples : 0));
  SORA_FUZZ_CHECK(st.repeated_rates <= st.samples);
  if (dups == DuplicatePolicy::error) SORA_FUZZ_CHECK(st.duplicate_rows == 0);
  if (st.samples >= 2) SORA_FUZZ_CHECK(st.min_dt_s > 0.0 && st.min_dt_s <= st.max_dt_s);
  const double p = reader.progress();
  SORA_FUZZ_CHECK(p <= 1.0);
  return out;
}

void check_resampled(const Outcome& direct, TraceFormat format, DuplicatePolicy dups,
                     double odr_hz) {
  TraceReader reader;
  if (reader.open(temp_path(), format, dups) != Status::ok) return;
  sora::sim_io::ResampledSource resampled(reader, odr_hz);
  const double last_t = direct.samples.empty() ? 0.0 : direct.samples.back().t_s;
  double previous_t = -1.0;
  for (int i = 0; i < kMaxResampled; ++i) {
    TraceSample s;
    const TraceRead r = resampled.next(s);
    if (r != TraceRead::sample) {
      // The resampler stops where its source stops, with the same outcome.
      if (r == TraceRead::error) SORA_FUZZ_CHECK(direct.last == TraceRead::error);
      break;
    }
    SORA_FUZZ_CHECK(std::isfinite(s.t_s) && finite3(s.rate_rad_s));
    SORA_FUZZ_CHECK(s.t_s > previous_t);
    SORA_FUZZ_CHECK(s.t_s <= last_t + kResampleTimeTol * std::fabs(last_t));
    previous_t = s.t_s;
  }
}

// with_nul read as without_nul, or refused loudly: an error (at open or
// later) after a prefix of without_nul's samples.
bool nul_is_text(const Outcome& with_nul, const Outcome& without_nul) {
  const Outcome& a = with_nul;
  const Outcome& b = without_nul;
  const bool refused = !a.opened || a.last == TraceRead::error;
  if (a.samples.size() > b.samples.size()) return false;
  if (!refused &&
      (a.opened != b.opened || a.last != b.last || a.samples.size() != b.samples.size())) {
    return false;
  }
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const TraceSample& x = a.samples[i];
    const TraceSample& y = b.samples[i];
    if (x.t_s != y.t_s || x.rate_rad_s.x != y.rate_rad_s.x || x.rate_rad_s.y != y.rate_rad_s.y ||
        x.rate_rad_s.z != y.rate_rad_s.z || x.has_truth != y.has_truth) {
      return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  const TraceFormat formats[4] = {TraceFormat::auto_detect, TraceFormat::csv, TraceFormat::euroc,
                                  TraceFormat::xio};
  const TraceFormat format = formats[mode & 3u];
  const DuplicatePolicy dups = (mode & 4u) != 0 ? DuplicatePolicy::error : DuplicatePolicy::drop;
  const double odr_hz[4] = {1000.0, 100.0, 3.0, 1e6};
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);

  const Outcome direct = read_all(text, format, dups);
  check_resampled(direct, format, dups, odr_hz[(mode >> 3) & 3u]);

  if (text.find('\0') != std::string::npos) {
    std::string replaced = text;
    for (char& c : replaced) c = c == '\0' ? '?' : c;
    SORA_FUZZ_CHECK(nul_is_text(direct, read_all(replaced, format, dups)));
  }
  return 0;
}
