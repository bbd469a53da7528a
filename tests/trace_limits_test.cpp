// SPDX-License-Identifier: MIT
// The trace reader on input that used to be misread or accepted silently
// (issue 12, section 3): non-finite time spans, int64 nanosecond extremes,
// NUL bytes, huge fields, non-regular files, repeated times, gaps, the
// recording's own spacing, and reading from memory.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_io_test_util.hpp"
#include "sora/sim_io/spacing.hpp"
#include "sora/sim_io/trace_reader.hpp"

namespace {

using sora::Status;
using sora::sim_io::DuplicatePolicy;
using sora::sim_io::Quatd;
using sora::sim_io::RepeatedTimePolicy;
using sora::sim_io::SpacingStats;
using sora::sim_io::TraceFormat;
using sora::sim_io::TraceRead;
using sora::sim_io::TraceReader;
using sora::sim_io::TraceSample;
using sora::sim_io::test::temp_path;
using sora::sim_io::test::write_fixture;

TraceRead read_all(TraceReader& r, std::vector<TraceSample>& out) {
  TraceSample s;
  while (true) {
    const TraceRead res = r.next(s);
    if (res != TraceRead::sample) return res;
    out.push_back(s);
  }
}

// Reads `text` from memory to its end; returns the final result.
TraceRead read_text(const std::string& text, std::vector<TraceSample>& out, TraceReader& r,
                    RepeatedTimePolicy repeated = RepeatedTimePolicy::error) {
  EXPECT_EQ(
      r.open_buffer(text, "mem.csv", TraceFormat::auto_detect, DuplicatePolicy::drop, repeated),
      Status::ok)
      << r.error().to_string();
  return read_all(r, out);
}

TEST(TraceReaderBuffer, ReadsTheSameAsTheFile) {
  const std::string text = "t_s,gx,gy,gz\n1.5,0.1,0.2,0.3\n1.51,0.4,0.5,0.6\n";
  TraceReader file;
  ASSERT_EQ(file.open(write_fixture("t.csv", text)), Status::ok);
  std::vector<TraceSample> a, b;
  ASSERT_EQ(read_all(file, a), TraceRead::end_of_trace);
  TraceReader mem;
  ASSERT_EQ(read_text(text, b, mem), TraceRead::end_of_trace);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_s, b[i].t_s);
    EXPECT_EQ(a[i].rate_rad_s, b[i].rate_rad_s);
  }
  EXPECT_EQ(mem.start_time_s(), 1.5);
  EXPECT_EQ(mem.where().file, "mem.csv");
  EXPECT_EQ(mem.where().line, 3u) << "the last sample returned";
}

TEST(TraceReaderLimits, TimeSpanThatIsNotAFiniteDoubleIsAnError) {
  // Both stamps are finite, their distance (3.4e308) is not: this used to
  // reach the resampler as an infinite dt and loop for ever.
  std::vector<TraceSample> s;
  TraceReader r;
  ASSERT_EQ(read_text("t_s,gx,gy,gz\n-1.7e308,0,0,0\n1.7e308,0,0,0\n", s, r), TraceRead::error);
  EXPECT_EQ(r.error().line, 3u);
  EXPECT_EQ(r.error().column, 1u);
  EXPECT_NE(r.error().message.find("not a finite number"), std::string::npos);
  EXPECT_EQ(s.size(), 1u);
}

TEST(TraceReaderLimits, NanosecondStampsAcrossTheWholeInt64Range) {
  // -9.2e18 and +9.2e18 ns: their difference, 1.84e19, overflows int64
  // (undefined behaviour, and a wrapped negative time before the fix). The
  // exact difference is 1.84e10 s.
  std::vector<TraceSample> s;
  TraceReader r;
  ASSERT_EQ(
      read_text("t_ns,gx,gy,gz\n-9200000000000000000,0,0,0\n9200000000000000000,0,0,0\n", s, r),
      TraceRead::end_of_trace)
      << r.error().to_string();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].t_s, 1.84e10);
  EXPECT_EQ(r.start_time_s(), -9.2e9);
}

TEST(TraceReaderLimits, NulByteIsAnErrorAtItsField) {
  std::vector<TraceSample> s;
  TraceReader r;
  const std::string text = std::string("t_s,gx,gy,gz\n0,0,0,0\n0.001,0,0") + '\0' + "5,0\n";
  ASSERT_EQ(read_text(text, s, r), TraceRead::error);
  EXPECT_EQ(r.error().line, 3u);
  EXPECT_EQ(r.error().column, 3u);
  EXPECT_NE(r.error().message.find("NUL byte"), std::string::npos);
}

TEST(TraceReaderLimits, AHugeFieldIsCutInTheMessage) {
  std::vector<TraceSample> s;
  TraceReader r;
  const std::string field(10'000'000, '7');
  ASSERT_EQ(read_text("t_s,gx,gy,gz\n0,0,0,0\n0.001," + field + "x,0,0\n", s, r), TraceRead::error);
  EXPECT_EQ(r.error().column, 2u);
  // 32 characters of the field, its length, and the words around them.
  EXPECT_LT(r.error().message.size(), 120u) << r.error().message.substr(0, 200);
  EXPECT_NE(r.error().message.find("10000001 characters"), std::string::npos);
}

TEST(TraceReaderLimits, DirectoriesAndPipesSayWhatTheyAre) {
  TraceReader dir;
  EXPECT_EQ(dir.open(::testing::TempDir()), Status::invalid_argument);
  EXPECT_NE(dir.error().message.find("is a directory"), std::string::npos)
      << dir.error().to_string();
  const std::string fifo = temp_path("fifo");
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  TraceReader pipe;  // must not block in open: a FIFO is refused before it is opened
  EXPECT_EQ(pipe.open(fifo), Status::invalid_argument);
  EXPECT_NE(pipe.error().message.find("is a pipe"), std::string::npos) << pipe.error().to_string();
  ::unlink(fifo.c_str());
}

TEST(TraceReaderLimits, EmptyLineInsideTheDataHasLineAndColumn) {
  std::vector<TraceSample> s;
  TraceReader r;
  ASSERT_EQ(read_text("t_s,gx,gy,gz\n0,0,0,0\n\n0.1,0,0,0\n", s, r), TraceRead::error);
  EXPECT_EQ(r.error().to_string(), "mem.csv:3:1: empty line inside the data");
}

// ---------------------------------------------------------------------------
// Repeated times
// ---------------------------------------------------------------------------

// Two rows at t = 0.001 with different rates and truth (RepoIMU-style).
// Truth: the identity, then a rotation by 0.2 rad about x (the second written
// with the opposite sign, which is the same attitude).
std::string repeated_time_trace() {
  const double a = 0.2;
  char row[200];
  std::snprintf(row, sizeof row, "0.001,0.3,0,0,%.17g,%.17g,0,0\n", -std::cos(a / 2),
                -std::sin(a / 2));
  return std::string("t_s,gx,gy,gz,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0.001,0.1,0,0,1,0,0,0\n") + row +
         "0.002,0,0,0,1,0,0,0\n";
}

TEST(TraceReaderRepeatedTime, IsAnErrorThatNamesTheRemedy) {
  std::vector<TraceSample> s;
  TraceReader r;
  ASSERT_EQ(read_text(repeated_time_trace(), s, r), TraceRead::error);
  EXPECT_EQ(r.error().line, 4u);
  EXPECT_NE(r.error().message.find("--repeated-time first|last|average"), std::string::npos);
}

TEST(TraceReaderRepeatedTime, KeepFirstLastOrAverage) {
  const double a = 0.2;
  struct Case {
    RepeatedTimePolicy policy;
    double rate_x;
    double truth_angle;  // rotation about x at t = 0.001
  };
  // average: mean rate (0.1 + 0.3) / 2; the normalised mean of the identity
  // and a rotation by a about x (signs aligned) is the rotation by a / 2.
  const Case cases[] = {{RepeatedTimePolicy::keep_first, 0.1, 0.0},
                        {RepeatedTimePolicy::keep_last, 0.3, a},
                        {RepeatedTimePolicy::average, 0.2, a / 2}};
  for (const Case& c : cases) {
    std::vector<TraceSample> s;
    TraceReader r;
    ASSERT_EQ(read_text(repeated_time_trace(), s, r, c.policy), TraceRead::end_of_trace)
        << to_string(c.policy) << ": " << r.error().to_string();
    ASSERT_EQ(s.size(), 3u) << to_string(c.policy);
    EXPECT_EQ(r.stats().repeated_times, 1u);
    EXPECT_EQ(r.stats().samples, 3u);
    EXPECT_DOUBLE_EQ(s[1].rate_rad_s.x, c.rate_x) << to_string(c.policy);
    ASSERT_TRUE(s[1].has_truth);
    const Quatd want{std::cos(c.truth_angle / 2), std::sin(c.truth_angle / 2), 0, 0};
    const double d = std::fabs(dot(s[1].truth, want));
    EXPECT_NEAR(d, 1.0, 1e-15) << to_string(c.policy);
    EXPECT_EQ(s[2].t_s, 0.002);
  }
}

TEST(TraceReaderRepeatedTime, PolicyNamesRoundTrip) {
  for (const RepeatedTimePolicy p : {RepeatedTimePolicy::error, RepeatedTimePolicy::keep_first,
                                     RepeatedTimePolicy::keep_last, RepeatedTimePolicy::average}) {
    RepeatedTimePolicy back = RepeatedTimePolicy::error;
    ASSERT_TRUE(parse_repeated_time_policy(to_string(p), back));
    EXPECT_EQ(back, p);
  }
  RepeatedTimePolicy x;
  EXPECT_FALSE(parse_repeated_time_policy("mean", x));
}

// ---------------------------------------------------------------------------
// Spacing and gaps
// ---------------------------------------------------------------------------

TEST(SpacingStats, MedianIsExactForOneRateAndCloseForJitter) {
  SpacingStats constant;
  for (int i = 0; i < 1000; ++i) constant.add(0.0035);
  constant.add(3600.0);
  EXPECT_EQ(constant.median_s(), 0.0035);
  EXPECT_EQ(constant.min_s(), 0.0035);
  EXPECT_EQ(constant.max_s(), 3600.0);

  // Jittered steps, against the median of the sorted list.
  SpacingStats jitter;
  std::vector<double> all;
  std::uint64_t x = 12345;
  for (int i = 0; i < 10001; ++i) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;  // LCG (Knuth MMIX)
    const double u = static_cast<double>(x >> 11) / 9007199254740992.0;
    const double dt = 0.01 * (1.0 + 0.2 * (u - 0.5));
    jitter.add(dt);
    all.push_back(dt);
  }
  std::sort(all.begin(), all.end());
  const double want = all[(all.size() - 1) / 2];
  // The documented bound: half a bucket of relative width 2^-12.
  constexpr double kMedianRelTol = 1.3e-4;
  EXPECT_NEAR(jitter.median_s(), want, kMedianRelTol * want);
}

TEST(TraceReaderGaps, StepsAboveTheThresholdAreMarkedAndCounted) {
  TraceReader r;
  ASSERT_EQ(r.open_buffer("t_s,gx,gy,gz\n0,0,0,0\n0.001,0,0,0\n0.002,0,0,0\n3600.002,0,0,0\n"
                          "3600.003,0,0,0\n",
                          "gap.csv"),
            Status::ok);
  r.set_gap_threshold_s(0.01);
  std::vector<TraceSample> s;
  ASSERT_EQ(read_all(r, s), TraceRead::end_of_trace);
  ASSERT_EQ(s.size(), 5u);
  for (std::size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i].after_gap, i == 3) << i;
  EXPECT_EQ(r.stats().gaps, 1u);
  EXPECT_DOUBLE_EQ(r.stats().gap_time_s, 3600.0);
  EXPECT_NEAR(r.stats().spacing.median_s(), 0.001, 1e-12);
  EXPECT_NEAR(r.stats().spacing.max_s(), 3600.0, 1e-9);
}

TEST(TraceReaderStats, PeakRateComponent) {
  std::vector<TraceSample> s;
  TraceReader r;
  ASSERT_EQ(read_text("t_s,gx,gy,gz\n0,1,-2000,3\n0.001,0,0,0\n", s, r), TraceRead::end_of_trace);
  EXPECT_EQ(r.stats().max_abs_rate_rad_s, 2000.0);
}

}  // namespace
