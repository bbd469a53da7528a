// SPDX-License-Identifier: MIT
// The replay, resampler, metrics and writers on input that used to hang,
// invent motion or pass silently (issue 12, section 3): gaps, sample caps,
// time resolution, checkpoint spacing, SVG ticks at huge times, biases that
// saturate the fixed lane, NaN lanes, absolute TUM times, the rest window.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_io_test_util.hpp"
#include "sora/sim_io/metrics.hpp"
#include "sora/sim_io/outputs.hpp"
#include "sora/sim_io/replay.hpp"
#include "sora/sim_io/trace_reader.hpp"

namespace {

using sora::Status;
using sora::sim_io::check_bias;
using sora::sim_io::ErrorTrack;
using sora::sim_io::GapPolicy;
using sora::sim_io::IntegratorKind;
using sora::sim_io::PlotPoint;
using sora::sim_io::QuantizerPath;
using sora::sim_io::Quatd;
using sora::sim_io::ReplayConfig;
using sora::sim_io::ReplayHooks;
using sora::sim_io::ReplayReport;
using sora::sim_io::ReplayStep;
using sora::sim_io::ResampledSource;
using sora::sim_io::TraceError;
using sora::sim_io::TraceField;
using sora::sim_io::TraceRead;
using sora::sim_io::TraceReader;
using sora::sim_io::TraceSample;
using sora::sim_io::TraceSource;
using sora::sim_io::Vec3d;
using sora::sim_io::test::ListSource;
using sora::sim_io::test::temp_path;

const double kPi = std::acos(-1.0);
// One count of a 16.4 LSB/(deg/s) gyro (ICM-42688-P at +-2000 deg/s,
// DS-000347 Table 1), rad/s: rates that are whole counts quantise exactly.
const double kRadPerCount = kPi / 180.0 / 16.4;
// The exact lane is the host's double exp map per step: over a few hundred
// steps it agrees with the closed-form rotation to ~1e-14 rad.
constexpr double kExactTol = 1e-12;

TraceSample at(double t_s, const Vec3d& rate, bool after_gap = false) {
  TraceSample s;
  s.t_s = t_s;
  s.rate_rad_s = rate;
  s.after_gap = after_gap;
  return s;
}

// 101 samples over 0..0.1 s, a 10 s hole, then 101 over 10.1..10.2 s, all
// at 940 counts about z.
std::vector<TraceSample> gap_trace(double rate) {
  std::vector<TraceSample> s;
  for (int k = 0; k <= 100; ++k) s.push_back(at(k * 1e-3, {0, 0, rate}));
  for (int k = 0; k <= 100; ++k) s.push_back(at(10.1 + k * 1e-3, {0, 0, rate}, k == 0));
  return s;
}

double angle_about_z(const Quatd& q) {
  return 2.0 * std::atan2(q.z, q.w);
}

TEST(ReplayGaps, HoldKeepsTheAttitudeAcrossTheGapAndCountsIt) {
  const double rate = 940 * kRadPerCount;
  ListSource source(gap_trace(rate), false);
  QuantizerPath gyro;
  ReplayConfig config;
  ReplayReport r;
  ASSERT_EQ(run_replay(source, gyro, config, r), Status::ok) << r.error.to_string();
  EXPECT_EQ(r.samples, 202u);
  EXPECT_EQ(r.steps, 200u) << "100 steps either side of the gap";
  EXPECT_EQ(r.gap_steps, 1u);
  EXPECT_NEAR(r.gap_time_s, 10.0, 1e-12);
  EXPECT_EQ(r.steps + r.gap_steps + 1, r.samples) << "every sample accounted for";
  // Rotated only over the 0.2 s of data, not the 10 s hole.
  EXPECT_NEAR(angle_about_z(r.exact_final), rate * 0.2, kExactTol);
  EXPECT_NEAR(r.rotation_rad, rate * 0.2, kExactTol);
  EXPECT_NEAR(r.max_dt_s, 1e-3, 1e-12) << "a held gap is not a step";
  const std::string summary = format_summary(r, {});
  EXPECT_NE(summary.find("gaps held: 1 steps over 10 s"), std::string::npos) << summary;
}

TEST(ReplayGaps, InterpolateIntegratesAcrossTheGap) {
  const double rate = 940 * kRadPerCount;
  ListSource source(gap_trace(rate), false);
  QuantizerPath gyro;
  ReplayConfig config;
  config.gap_policy = GapPolicy::interpolate;
  ReplayReport r;
  ASSERT_EQ(run_replay(source, gyro, config, r), Status::ok) << r.error.to_string();
  EXPECT_EQ(r.steps, 201u);
  EXPECT_EQ(r.gap_steps, 0u);
  EXPECT_NEAR(r.rotation_rad, rate * 10.2, 1e-9);
}

TEST(ResampledSourceGaps, HoldInventsNoSampleInsideAGap) {
  const std::vector<TraceSample> s = {at(0.0, {1, 0, 0}), at(0.001, {1, 0, 0}),
                                      at(0.002, {1, 0, 0}), at(5.0, {2, 0, 0}, true),
                                      at(5.001, {2, 0, 0})};
  {
    ListSource list(s, false);
    ResampledSource rs(list, 1000.0, GapPolicy::hold);
    std::vector<TraceSample> out;
    TraceSample x;
    while (rs.next(x) == TraceRead::sample) out.push_back(x);
    ASSERT_EQ(out.size(), 5u);
    EXPECT_EQ(out[3].t_s, 5.0);
    EXPECT_TRUE(out[3].after_gap);
    EXPECT_EQ(out[3].rate_rad_s.x, 2.0) << "the sample after the gap as it is";
    EXPECT_NEAR(out[4].t_s, 5.001, 1e-12);
    EXPECT_FALSE(out[4].after_gap);
  }
  {
    ListSource list(s, false);
    ResampledSource rs(list, 1000.0, GapPolicy::interpolate);
    std::uint64_t n = 0;
    TraceSample x;
    while (rs.next(x) == TraceRead::sample) ++n;
    EXPECT_EQ(n, 5002u) << "0 .. 5.001 s at 1 kHz";
  }
}

TEST(ResampledSourceLimits, SampleCapIsAnErrorWithItsLocation) {
  ListSource list({at(0.0, {}), at(1.0, {})}, false);
  ResampledSource rs(list, 1000.0, GapPolicy::hold, 10);
  TraceSample x;
  for (int i = 0; i < 10; ++i) ASSERT_EQ(rs.next(x), TraceRead::sample) << i;
  ASSERT_EQ(rs.next(x), TraceRead::error);
  EXPECT_NE(rs.error().message.find("more than 10 samples"), std::string::npos)
      << rs.error().to_string();
  EXPECT_EQ(rs.error().file, "list.csv");
  // A stream of exactly the cap ends normally: 0, 1 ms, ..., 9 ms.
  ListSource exact({at(0.0, {}), at(0.009, {})}, false);
  ResampledSource capped(exact, 1000.0, GapPolicy::hold, 10);
  std::uint64_t n = 0;
  TraceRead res;
  while ((res = capped.next(x)) == TraceRead::sample) ++n;
  EXPECT_EQ(res, TraceRead::end_of_trace) << capped.error().to_string();
  EXPECT_EQ(n, 10u);
}

TEST(ResampledSourceLimits, TimeThatNoLongerAdvancesIsAnError) {
  // At 1e17 s a double's step is 16 s: t + 1 ms == t. This used to return
  // the same time for ever.
  ListSource list({at(1e17, {}), at(1e17 + 64.0, {})}, false);
  ResampledSource rs(list, 1000.0);
  TraceSample x;
  ASSERT_EQ(rs.next(x), TraceRead::sample);
  ASSERT_EQ(rs.next(x), TraceRead::error);
  EXPECT_NE(rs.error().message.find("no longer advances"), std::string::npos)
      << rs.error().to_string();
}

// A gyro path that fails on its n-th read.
class FailingPath final : public sora::sim_io::GyroPath {
 public:
  explicit FailingPath(int fail_at) : fail_at_(fail_at) {}
  Status read(const TraceSample& s, sora::sim_io::GyroReading& out) override {
    if (++reads_ == fail_at_) return Status::unavailable;
    return q_.read(s, out);
  }
  double rad_s_per_lsb() const override { return q_.rad_s_per_lsb(); }
  std::string description() const override { return "failing"; }

 private:
  QuantizerPath q_;
  int fail_at_;
  int reads_ = 0;
};

// A source whose third sample repeats the second's time, reading its time
// from column 5 of "clock.csv".
class StuckClockSource final : public TraceSource {
 public:
  TraceRead next(TraceSample& out) override {
    if (n_ == 3) return TraceRead::end_of_trace;
    out = TraceSample{};
    out.t_s = n_ == 0 ? 0.0 : 0.001;
    ++n_;
    return TraceRead::sample;
  }
  const TraceError& error() const override { return error_; }
  bool has_truth_columns() const override { return false; }
  TraceError where() const override { return {"clock.csv", n_ + 1, 0, ""}; }
  std::uint32_t column_of(TraceField field) const override {
    return field == TraceField::time ? 5 : 2;
  }
  std::string description() const override { return "stuck clock"; }

 private:
  std::uint64_t n_ = 0;
  TraceError error_;
};

TEST(ReplayErrors, ATimeThatDoesNotAdvanceNamesTheTimeColumn) {
  StuckClockSource source;
  QuantizerPath gyro;
  ReplayReport r;
  EXPECT_EQ(run_replay(source, gyro, ReplayConfig{}, r), Status::invalid_argument);
  EXPECT_EQ(r.error.to_string(), "clock.csv:4:5: samples not increasing in time");
}

TEST(ReplayErrors, GyroPathFailureNamesTheTraceLine) {
  TraceReader reader;
  // gx in column 3: the error points at the sample's rate columns.
  ASSERT_EQ(reader.open_buffer("t_s,gz,gx,gy\n0,0,0,0\n0.001,0,0,0\n0.002,0,0,0\n0.003,0,0,0\n",
                               "mem.csv"),
            Status::ok);
  FailingPath gyro(3);
  ReplayReport r;
  EXPECT_EQ(run_replay(reader, gyro, ReplayConfig{}, r), Status::unavailable);
  EXPECT_EQ(r.error.to_string(), "mem.csv:4:3: gyro path failed: unavailable");
}

TEST(ReplayBias, BiasBeyondTheFixedLanesRangeIsRefused) {
  const double lsb = kRadPerCount;  // full scale 32768 counts = 34.9 rad/s
  std::string why;
  EXPECT_EQ(check_bias({200, 0, 0}, lsb, true, why), Status::invalid_argument);
  EXPECT_NE(why.find("full scale"), std::string::npos) << why;
  EXPECT_EQ(check_bias({0, 0, 30}, lsb, true, why), Status::ok) << why;
  EXPECT_EQ(check_bias({0, std::nan(""), 0}, lsb, false, why), Status::invalid_argument);
  // 4.5 LSB/(deg/s): full scale 127.1 rad/s, so 1 rad/s of bias leaves the
  // fixed lane's +-128 rad/s; a float lane takes it.
  const double wide = kPi / 180.0 / 4.5;
  EXPECT_EQ(check_bias({1, 0, 0}, wide, true, why), Status::invalid_argument);
  EXPECT_NE(why.find("fixed lane"), std::string::npos) << why;
  EXPECT_EQ(check_bias({1, 0, 0}, wide, false, why), Status::ok);
  // run_replay checks it too.
  ListSource source({at(0.0, {}), at(0.001, {})}, false);
  QuantizerPath gyro;
  ReplayConfig config;
  config.bias_rad_s = {200, 0, 0};
  ReplayReport r;
  EXPECT_EQ(run_replay(source, gyro, config, r), Status::invalid_argument);
}

TEST(ReplayFailures, ANonFiniteLaneIsAFailureWhateverTheChecks) {
  ReplayReport clean;
  clean.lanes[0].active = true;
  clean.lanes[0].vs_exact.add(1.0, 1e-7);
  EXPECT_TRUE(replay_failures(clean).empty());

  ReplayReport r;
  r.t_end_s = 3.0;
  for (auto& l : r.lanes) l.final_attitude = Quatd::identity();
  r.lanes[0].active = true;
  r.lanes[0].vs_exact.add(1.0, 1e-7);
  r.lanes[1].active = true;
  r.lanes[1].kind = IntegratorKind::float32;
  r.lanes[1].vs_exact.add(1.0, 1e-6);
  r.lanes[1].vs_exact.add(2.5, std::nan(""));
  r.lanes[1].vs_exact.add(3.0, std::nan(""));
  r.lanes[2].active = true;
  r.lanes[2].kind = IntegratorKind::float64;
  r.lanes[2].final_attitude = {std::nan(""), 0, 0, 0};  // no NaN error recorded, yet not finite
  const std::vector<std::string> f = replay_failures(r);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0], "float: non-finite attitude (NaN) from t = 2.5 s");
  EXPECT_EQ(f[1], "double: non-finite attitude (NaN) from t = 3 s");
  EXPECT_EQ(r.lanes[1].vs_exact.nan_count(), 2u);
  const std::string summary = format_summary(r, {});
  EXPECT_NE(summary.find("NON-FINITE"), std::string::npos) << summary;
}

TEST(ErrorTrackLimits, TinyCheckpointSpacingFinishesAndStaysBounded) {
  // every 1e-300 s: the next-checkpoint loop stepped once per multiple
  // (1e297 iterations at t = 1 ms); it is one division now.
  ErrorTrack t(1e-300, 0.0);
  t.add(0.0, 0.1);
  t.add(1e-3, 0.2);
  t.add(2e-3, 0.3);
  EXPECT_EQ(t.checkpoints().size(), 3u);
  ErrorTrack many(1.0, 0.0);
  for (int k = 0; k < static_cast<int>(ErrorTrack::max_checkpoints) + 5; ++k) many.add(k, 0.0);
  EXPECT_EQ(many.checkpoints().size(), ErrorTrack::max_checkpoints);
  EXPECT_EQ(many.dropped_checkpoints(), 5u);
}

TEST(OutputsLimits, SvgTicksAtHugeTimesFinish) {
  // t ~ 1e17 s with a 64 s span: a 5 s tick step is below the double's 16 s
  // resolution there, and the float tick counter never advanced.
  ReplayReport r;
  r.lanes[0].active = true;
  PlotPoint p;
  p.t_s = 1e17;
  r.plot.add(p);
  p.t_s = 1e17 + 64.0;
  r.plot.add(p);
  const std::string svg = render_svg(r, "huge");
  std::size_t lines = 0;
  for (std::size_t i = svg.find("<line"); i != std::string::npos; i = svg.find("<line", i + 1))
    ++lines;
  EXPECT_LT(lines, 200u);
  EXPECT_EQ(svg.compare(svg.size() - 7, 7, "</svg>\n"), 0);
}

TEST(OutputsTum, TimestampsAreAbsolute) {
  // A trace starting at 1.38 s: the TUM file carries 1.38, 1.381, ... (it
  // used to take the start time before the first row was read: 0.000).
  TraceReader reader;
  ASSERT_EQ(reader.open_buffer("t_s,gx,gy,gz\n1.38,0,0,0\n1.381,0,0,0\n1.382,0,0,0\n", "abs.csv"),
            Status::ok);
  const std::string path = temp_path("abs.tum");
  std::string why;
  sora::sim_io::TumWriter tum;
  ASSERT_EQ(tum.open(path, IntegratorKind::fixed, why), Status::ok) << why;
  ReplayHooks hooks;
  hooks.on_step = [&](const ReplayStep& s) { tum.write(s); };
  QuantizerPath gyro;
  ReplayReport r;
  ASSERT_EQ(run_replay(reader, gyro, ReplayConfig{}, r, hooks), Status::ok);
  ASSERT_EQ(tum.close(why), Status::ok) << why;
  EXPECT_EQ(r.start_time_s, 1.38);
  std::ifstream in(path);
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(first.substr(0, 12), "1.380000000 ") << first;
  EXPECT_EQ(second.substr(0, 12), "1.381000000 ") << second;
}

TEST(RestBias, WindowLongerThanTheTraceIsAnError) {
  TraceReader reader;
  ASSERT_EQ(reader.open_buffer("t_s,gx,gy,gz\n0,0,0,0\n0.001,0,0,0\n0.002,0,0,0\n", "rest.csv"),
            Status::ok);
  QuantizerPath gyro;
  sora::sim_io::RestBiasEstimator bias(5.0);
  sora::sim_io::TraceError error;
  EXPECT_EQ(estimate_rest_bias(reader, gyro, 5.0, bias, error), Status::failed_precondition);
  EXPECT_NE(error.message.find("longer than the trace"), std::string::npos) << error.message;
}

TEST(RestBias, RmsRateIncludesTheMean) {
  sora::sim_io::RestBiasEstimator b(1.0);
  ASSERT_TRUE(b.add(0.0, {3, 4, 0}));
  ASSERT_TRUE(b.add(0.5, {3, 4, 0}));
  EXPECT_DOUBLE_EQ(b.rms_rate_rad_s(), 5.0);  // |(3, 4, 0)|
  EXPECT_EQ(b.rms_deviation_rad_s(), 0.0);
  EXPECT_EQ(b.last_t_s(), 0.5);
}

TEST(GapPolicyNames, RoundTrip) {
  for (const GapPolicy p : {GapPolicy::hold, GapPolicy::interpolate}) {
    GapPolicy back = GapPolicy::interpolate;
    ASSERT_TRUE(parse_gap_policy(to_string(p), back));
    EXPECT_EQ(back, p);
  }
  GapPolicy x;
  EXPECT_FALSE(parse_gap_policy("fill", x));
}

}  // namespace
