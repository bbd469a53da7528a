// SPDX-License-Identifier: MIT
// Contracts of the replay pipeline, metrics and writers (sora/sim_io/
// replay.hpp, metrics.hpp, outputs.hpp) on synthetic cases with known answers.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_io_test_util.hpp"
#include "sora/sim/accuracy.hpp"
#include "sora/sim/motion.hpp"
#include "sora/sim_io/metrics.hpp"
#include "sora/sim_io/motion_source.hpp"
#include "sora/sim_io/outputs.hpp"
#include "sora/sim_io/replay.hpp"
#include "sora/sim_io/trace_reader.hpp"

namespace {

using sora::Status;
using sora::sim_io::ErrorTrack;
using sora::sim_io::IntegratorKind;
using sora::sim_io::MotionSource;
using sora::sim_io::PlotPoint;
using sora::sim_io::PlotSeries;
using sora::sim_io::QuantizerPath;
using sora::sim_io::Quatd;
using sora::sim_io::ReplayConfig;
using sora::sim_io::ReplayHooks;
using sora::sim_io::ReplayReport;
using sora::sim_io::ReplayStep;
using sora::sim_io::ResampledSource;
using sora::sim_io::TraceRead;
using sora::sim_io::TraceReader;
using sora::sim_io::TraceSample;
using sora::sim_io::Vec3d;
using sora::sim_io::test::write_fixture;

const double kPi = std::acos(-1.0);

Quatd axis_angle(const Vec3d& axis, double angle) {
  const double n = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
  const double s = std::sin(angle / 2) / n;
  return {std::cos(angle / 2), s * axis.x, s * axis.y, s * axis.z};
}

using sora::sim_io::test::ListSource;

// ---------------------------------------------------------------------------
// Metrics
// ---------------------------------------------------------------------------

TEST(ErrorAngle, KnownAnglesAndSignInvariance) {
  const Quatd truth = axis_angle({1, 2, 3}, 0.7);
  const Quatd est = axis_angle({0, 0, 1}, 0.25) * truth;  // est = d (x) truth
  EXPECT_NEAR(sora::sim_io::error_angle_rad(est, truth), 0.25, 1e-15);
  EXPECT_NEAR(sora::sim_io::error_angle_rad(-1.0 * est, truth), 0.25, 1e-15)
      << "q and -q are the same attitude (truth sign flips across a gap)";
  EXPECT_NEAR(sora::sim_io::error_angle_rad(est, -1.0 * truth), 0.25, 1e-15);
  EXPECT_NEAR(sora::sim_io::error_angle_rad(truth, truth), 0.0, 1e-16);
  EXPECT_NEAR(sora::sim_io::error_angle_rad(axis_angle({0, 1, 0}, kPi), Quatd::identity()), kPi,
              1e-15);
  // Tiny angles keep their relative precision (no acos).
  EXPECT_NEAR(sora::sim_io::error_angle_rad(axis_angle({1, 0, 0}, 1e-9), Quatd::identity()), 1e-9,
              1e-22);
}

TEST(ErrorAngle, SmallAngleSeriesAgreesWithAtan2OnBothSidesOfItsSwitch) {
  // error_angle_rad takes a Taylor series below t = |vec| / |w| = 1/32 (an
  // angle of 2 atan(1/32) = 0.0625 rad); the reference is 2 atan2 on the
  // same quaternion, computed here.
  constexpr double kRelTol = 4e-16;  // a few ulp: the series' own rounding
  for (double angle = 1e-12; angle < 0.2; angle *= 1.37) {
    const Quatd d = axis_angle({0.3, -0.5, 0.8}, angle);
    const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    const double expected = 2.0 * std::atan2(v, std::fabs(d.w));
    EXPECT_NEAR(sora::sim_io::error_angle_rad(d, Quatd::identity()), expected, expected * kRelTol)
        << angle;
  }
}

TEST(ErrorTrack, FinalMaxRmsAndCheckpoints) {
  ErrorTrack t(1.0, 0.5);  // every second from t = 0.5
  const double errors[] = {0.0, 3.0, 4.0, 1.0, 2.0};
  const double times[] = {0.5, 0.9, 1.6, 2.5, 4.0};
  for (int i = 0; i < 5; ++i) t.add(times[i], errors[i]);
  EXPECT_EQ(t.final_rad(), 2.0);
  EXPECT_EQ(t.final_t_s(), 4.0);
  EXPECT_EQ(t.max_rad(), 4.0);
  EXPECT_EQ(t.max_t_s(), 1.6);
  EXPECT_DOUBLE_EQ(t.rms_rad(), std::sqrt(30.0 / 5.0));
  // Checkpoints at the first comparison at or after 0.5, 1.5, 2.5, 3.5 (4.0 covers 3.5).
  ASSERT_EQ(t.checkpoints().size(), 4u);
  EXPECT_EQ(t.checkpoints()[0].t_s, 0.5);
  EXPECT_EQ(t.checkpoints()[1].t_s, 1.6);
  EXPECT_EQ(t.checkpoints()[2].t_s, 2.5);
  EXPECT_EQ(t.checkpoints()[3].t_s, 4.0);
  EXPECT_EQ(t.checkpoints()[3].error_rad, 2.0);
}

TEST(RestBiasEstimator, MeanOverTheRestPeriodOnly) {
  sora::sim_io::RestBiasEstimator b(1.0);
  EXPECT_TRUE(b.add(0.0, {1.0, 2.0, -1.0}));
  EXPECT_TRUE(b.add(0.5, {3.0, 2.0, -3.0}));
  EXPECT_FALSE(b.add(1.0, {100.0, 100.0, 100.0})) << "t = rest_s is past the period";
  EXPECT_EQ(b.count(), 2u);
  EXPECT_EQ(b.bias_rad_s(), (Vec3d{2.0, 2.0, -2.0}));
  EXPECT_DOUBLE_EQ(b.rms_deviation_rad_s(), std::sqrt(2.0));
}

TEST(PlotSeries, StaysBoundedAndEvenlySpaced) {
  PlotSeries p(16);
  for (int i = 0; i < 1000; ++i) {
    PlotPoint pt;
    pt.t_s = i;
    p.add(pt);
  }
  ASSERT_LT(p.points().size(), 16u);
  ASSERT_GE(p.points().size(), 7u);
  const double step = p.points()[1].t_s - p.points()[0].t_s;
  EXPECT_EQ(step, static_cast<double>(p.stride()));
  for (std::size_t i = 1; i < p.points().size(); ++i) {
    EXPECT_EQ(p.points()[i].t_s - p.points()[i - 1].t_s, step);
  }
  EXPECT_EQ(p.points()[0].t_s, 0.0);
}

// ---------------------------------------------------------------------------
// Replay
// ---------------------------------------------------------------------------

// Constant rate exactly representable in counts (sora-accuracy's check):
// the quantised samples are the motion, so exact == truth to roundoff and
// each lane's error vs truth is its numerical error.
TEST(Replay, ConstantRateMatchesExactTruth) {
  const sora::sim::ConstantRateCheck check;
  const sora::sim::SampleFormat format;
  sora::sim::Scenario scenario;
  ASSERT_EQ(check.scenario(format, scenario), Status::ok);
  MotionSource source(scenario, format.dt_s, 20001, "spin");
  QuantizerPath gyro;
  ReplayConfig config;
  config.run = {{true, true, true}};
  config.start_from_truth = true;
  ReplayReport r;
  ASSERT_EQ(run_replay(source, gyro, config, r), Status::ok) << r.error.to_string();
  EXPECT_EQ(r.samples, 20001u);
  EXPECT_EQ(r.steps, 20000u);
  EXPECT_EQ(r.clipped_samples, 0u);
  EXPECT_NEAR(r.t_end_s, 20.0, 1e-12);
  EXPECT_LT(r.exact_vs_truth.max_rad(), 1e-12);
  for (const auto& lane : r.lanes) {
    EXPECT_EQ(lane.raw_steps, 20000u) << to_string(lane.kind) << ": constant dt, no bias: raw path";
    EXPECT_EQ(lane.rate_steps, 0u);
    EXPECT_EQ(lane.failed_updates, 0u);
  }
  EXPECT_LT(r.lane(IntegratorKind::fixed).vs_truth.max_rad(), sora::sim::fixed_q30_target_rad);
  EXPECT_LT(r.lane(IntegratorKind::float32).vs_truth.max_rad(), sora::sim::float32_target_rad);
  EXPECT_LT(r.lane(IntegratorKind::float64).vs_exact.max_rad(), 1e-12);
  // 20 s at 360 deg/s: 20 turns, rotation 40 pi.
  EXPECT_NEAR(r.rotation_rad, 40 * kPi, 1e-9);
}

// A trace with a varying dt and a known bias: every lane takes the rate path,
// and with the bias removed they follow the closed-form truth.
TEST(Replay, VaryingDtAndBiasTakeTheRatePath) {
  const Vec3d rate{0.5, -0.25, 1.0};  // rad/s, true body rate
  const Vec3d bias{0.01, -0.02, 0.005};
  std::vector<TraceSample> samples;
  double t = 0.0;
  for (int k = 0; k < 4000; ++k) {
    TraceSample s;
    s.t_s = t;
    s.rate_rad_s = rate + bias;
    s.has_truth = true;
    const double n = std::sqrt(rate.x * rate.x + rate.y * rate.y + rate.z * rate.z);
    s.truth = axis_angle(rate, n * t);
    samples.push_back(s);
    t += (k % 3 == 0) ? 0.002 : 0.0035;
  }
  // Bias expressed in whole counts so that quantisation does not blur it:
  // the test asks only whether the pipeline removes what it is told.
  QuantizerPath gyro;
  const double lsb = gyro.rad_s_per_lsb();
  for (TraceSample& s : samples) {
    s.rate_rad_s = {std::round(s.rate_rad_s.x / lsb) * lsb, std::round(s.rate_rad_s.y / lsb) * lsb,
                    std::round(s.rate_rad_s.z / lsb) * lsb};
  }
  ListSource source(samples);
  ReplayConfig config;
  config.run = {{true, true, true}};
  config.start_from_truth = true;
  config.bias_rad_s = bias;
  ReplayReport r;
  ASSERT_EQ(run_replay(source, gyro, config, r), Status::ok) << r.error.to_string();
  for (const auto& lane : r.lanes) {
    EXPECT_EQ(lane.raw_steps, 0u) << to_string(lane.kind);
    EXPECT_EQ(lane.rate_steps, r.steps) << to_string(lane.kind);
  }
  EXPECT_NEAR(r.min_dt_s, 0.002, 1e-12);
  EXPECT_NEAR(r.max_dt_s, 0.0035, 1e-12);
  // Remaining truth error: the quantisation of rate + bias (< 0.5 LSB per
  // axis, ~5e-4 rad/s) over 12 s.
  EXPECT_LT(r.exact_vs_truth.final_rad(), 0.5 * lsb * std::sqrt(3.0) * 12.0);
  EXPECT_LT(r.lane(IntegratorKind::fixed).vs_exact.max_rad(), 1e-6);
  EXPECT_LT(r.lane(IntegratorKind::float32).vs_exact.max_rad(), 1e-5);
  EXPECT_LT(r.lane(IntegratorKind::float64).vs_exact.max_rad(), 1e-12);
}

TEST(Replay, StartFromTruthSkipsTheSamplesBeforeIt) {
  std::vector<TraceSample> samples(6);
  for (int k = 0; k < 6; ++k) {
    samples[k].t_s = 0.01 * k;
    samples[k].has_truth = k >= 2;
    samples[k].truth = axis_angle({0, 1, 0}, 1.0);
  }
  ListSource source(samples);
  QuantizerPath gyro;
  ReplayConfig config;
  config.start_from_truth = true;
  ReplayReport r;
  std::vector<double> step_times;
  ReplayHooks hooks;
  hooks.on_step = [&](const ReplayStep& s) { step_times.push_back(s.t_s); };
  ASSERT_EQ(run_replay(source, gyro, config, r, hooks), Status::ok);
  EXPECT_EQ(r.skipped_before_start, 2u);
  EXPECT_EQ(r.steps, 3u);
  EXPECT_DOUBLE_EQ(r.t_start_s, 0.02);
  ASSERT_EQ(step_times.size(), 4u) << "the start attitude, then one per step";
  EXPECT_EQ(r.exact_vs_truth.max_rad(), 0.0) << "zero rate from the truth: exact stays on it";
  EXPECT_NEAR(sora::sim_io::error_angle_rad(r.lane(IntegratorKind::fixed).final_attitude,
                                            axis_angle({0, 1, 0}, 1.0)),
              0.0, 1e-8);
}

TEST(Replay, NothingToIntegrateIsAnError) {
  QuantizerPath gyro;
  ReplayReport r;
  {
    std::vector<TraceSample> samples(3);
    samples[1].t_s = 0.1;
    samples[2].t_s = 0.2;
    ListSource source(samples, false);
    ReplayConfig config;
    config.start_from_truth = true;
    EXPECT_EQ(run_replay(source, gyro, config, r), Status::failed_precondition);
    EXPECT_NE(r.error.message.find("no sample with truth"), std::string::npos);
  }
  {
    ListSource source(std::vector<TraceSample>(1));
    EXPECT_EQ(run_replay(source, gyro, ReplayConfig{}, r), Status::failed_precondition);
  }
}

TEST(Replay, ReaderErrorsStopTheReplayWithTheirLocation) {
  const std::string path =
      write_fixture("bad.csv", "t_s,gx,gy,gz\n0,0,0,0\n0.1,0,0,0\n0.2,0,oops,0\n");
  TraceReader reader;
  ASSERT_EQ(reader.open(path), Status::ok);
  QuantizerPath gyro;
  ReplayReport r;
  EXPECT_EQ(run_replay(reader, gyro, ReplayConfig{}, r), Status::invalid_argument);
  EXPECT_EQ(r.error.line, 4u);
  EXPECT_EQ(r.error.column, 3u);
}

TEST(ResampledSource, InterpolatesRateAndTruth) {
  std::vector<TraceSample> samples(4);
  samples[0] = {1.0, {0.0, 1.0, 2.0}, true, Quatd::identity()};
  samples[1] = {1.3, {3.0, 1.0, -1.0}, true, axis_angle({0, 0, 1}, 0.3)};
  samples[2] = {1.4, {3.0, 2.0, -1.0}, false, Quatd::identity()};
  samples[3] = {1.95, {3.0, 2.0, 10.0}, false, Quatd::identity()};
  ListSource list(samples);
  ResampledSource rs(list, 10.0);  // t = 1.0, 1.1, ..., 1.9: by index from the first sample
  std::vector<TraceSample> out;
  TraceSample s;
  while (rs.next(s) == TraceRead::sample) out.push_back(s);
  ASSERT_EQ(out.size(), 10u);
  for (std::size_t n = 0; n < out.size(); ++n) {
    EXPECT_NEAR(out[n].t_s, 1.0 + 0.1 * static_cast<double>(n), 1e-12) << n;
  }
  EXPECT_NEAR(out[1].rate_rad_s.x, 1.0, 1e-12);
  EXPECT_NEAR(out[2].rate_rad_s.z, 0.0, 1e-12);
  ASSERT_TRUE(out[1].has_truth);
  EXPECT_NEAR(sora::sim_io::error_angle_rad(out[1].truth, axis_angle({0, 0, 1}, 0.1)), 0.0, 2e-4)
      << "normalised linear blend of the bracketing truths";
  EXPECT_NEAR(out[3].rate_rad_s.x, 3.0, 1e-12);
  EXPECT_NEAR(out[4].rate_rad_s.y, 2.0, 1e-12);
  EXPECT_FALSE(out[4].has_truth) << "one side without truth: a gap";
  EXPECT_NEAR(out[9].rate_rad_s.z, -1.0 + 11.0 * 0.5 / 0.55, 1e-9);
}

// ---------------------------------------------------------------------------
// Outputs parse back
// ---------------------------------------------------------------------------

std::vector<std::vector<std::string>> read_rows(const std::string& path, char sep) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, sep)) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

TEST(Outputs, GeneratedTraceReadsBackBitExact) {
  sora::sim::Scenario scenario(axis_angle({1, -1, 2}, 0.4));
  sora::sim::Coning cone;
  cone.half_angle_rad = 0.1;
  cone.coning_rate_rad_s = 2 * kPi * 3;
  ASSERT_EQ(scenario.add(sora::sim::Segment::cone(cone, 1.0)), Status::ok);
  MotionSource gen(scenario, 1e-3, 1001, "coning");
  const std::string path = sora::sim_io::test::temp_path("gen.csv");
  std::uint64_t rows = 0;
  std::string why;
  ASSERT_EQ(write_trace_csv(gen, path, rows, why), Status::ok) << why;
  EXPECT_EQ(rows, 1001u);

  MotionSource again(scenario, 1e-3, 1001, "coning");
  TraceReader reader;
  ASSERT_EQ(reader.open(path), Status::ok) << reader.error().to_string();
  TraceSample a, b;
  std::uint64_t n = 0;
  while (reader.next(a) == TraceRead::sample) {
    ASSERT_EQ(again.next(b), TraceRead::sample);
    ASSERT_EQ(a.t_s, b.t_s) << n;
    ASSERT_EQ(a.rate_rad_s, b.rate_rad_s) << n;
    ASSERT_TRUE(a.has_truth);
    ASSERT_LT(sora::sim_io::error_angle_rad(a.truth, b.truth), 1e-15) << n;
    ++n;
  }
  EXPECT_EQ(n, 1001u);
}

TEST(Outputs, TrajectoryCsvTumSvgAndSummary) {
  const sora::sim::ConstantRateCheck check;
  const sora::sim::SampleFormat format;
  sora::sim::Scenario scenario;
  ASSERT_EQ(check.scenario(format, scenario), Status::ok);
  MotionSource source(scenario, format.dt_s, 1001, "spin");
  QuantizerPath gyro;
  ReplayConfig config;
  config.start_from_truth = true;
  config.every_s = 0.25;
  config.plot_points = 64;

  const std::string csv_path = sora::sim_io::test::temp_path("traj.csv");
  const std::string tum_path = sora::sim_io::test::temp_path("traj.tum");
  std::string why;
  sora::sim_io::TrajectoryCsvWriter csv;
  sora::sim_io::TumWriter tum;
  ASSERT_EQ(csv.open(csv_path, config.run, why), Status::ok) << why;
  ASSERT_EQ(tum.open(tum_path, IntegratorKind::fixed, why), Status::ok) << why;
  ReplayHooks hooks;
  hooks.on_step = [&](const ReplayStep& s) {
    csv.write(s);
    tum.write(s);
  };
  ReplayReport r;
  ASSERT_EQ(run_replay(source, gyro, config, r, hooks), Status::ok);
  ASSERT_EQ(csv.close(why), Status::ok) << why;
  ASSERT_EQ(tum.close(why), Status::ok) << why;

  const auto csv_rows = read_rows(csv_path, ',');
  ASSERT_EQ(csv_rows.size(), 1u + 1001u) << "header, start, one row per step";
  EXPECT_EQ(csv_rows[0],
            (std::vector<std::string>{"t_s", "fixed_qw", "fixed_qx", "fixed_qy", "fixed_qz",
                                      "float_qw", "float_qx", "float_qy", "float_qz"}));
  const auto& last = csv_rows.back();
  ASSERT_EQ(last.size(), 9u);
  EXPECT_NEAR(std::stod(last[0]), 1.0, 1e-9);
  const Quatd fixed_final = r.lane(IntegratorKind::fixed).final_attitude;
  const Quatd parsed{std::stod(last[1]), std::stod(last[2]), std::stod(last[3]),
                     std::stod(last[4])};
  EXPECT_LT(sora::sim_io::error_angle_rad(parsed, fixed_final), 1e-9);

  const auto tum_rows = read_rows(tum_path, ' ');
  ASSERT_EQ(tum_rows.size(), 1u + 1001u);
  EXPECT_EQ(tum_rows[0][0], "#");
  ASSERT_EQ(tum_rows.back().size(), 8u) << "t tx ty tz qx qy qz qw";
  EXPECT_NEAR(std::stod(tum_rows.back()[0]), 1.0, 1e-9) << "a generator starts at 0 s";
  EXPECT_EQ(tum_rows.back()[1], "0");
  const Quatd tq{std::stod(tum_rows.back()[7]), std::stod(tum_rows.back()[4]),
                 std::stod(tum_rows.back()[5]), std::stod(tum_rows.back()[6])};
  EXPECT_LT(sora::sim_io::error_angle_rad(tq, fixed_final), 1e-9);

  const std::string svg = sora::sim_io::render_svg(r, "test <&> plot");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg.find("test &lt;&amp;&gt; plot"), std::string::npos) << "text is escaped";
  EXPECT_NE(svg.find("Error angle vs truth"), std::string::npos);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.compare(svg.size() - 7, 7, "</svg>\n"), 0);
  EXPECT_LE(r.plot.points().size(), 64u);

  const std::string summary = sora::sim_io::format_summary(r, {"note line"});
  EXPECT_NE(summary.find("note line"), std::string::npos);
  EXPECT_NE(summary.find("fixed"), std::string::npos);
  EXPECT_NE(summary.find("exact"), std::string::npos);
  EXPECT_NE(summary.find("error every checkpoint"), std::string::npos);
  int lines = 0;
  for (const char c : summary) lines += c == '\n';
  EXPECT_LE(lines, 24) << "one screen:\n" << summary;
}

TEST(Outputs, UnwritablePathIsReported) {
  std::string why;
  sora::sim_io::TrajectoryCsvWriter csv;
  EXPECT_EQ(csv.open("/nonexistent-dir/x.csv", {{true, false, false}}, why), Status::unavailable);
  EXPECT_NE(why.find("/nonexistent-dir/x.csv"), std::string::npos);
  EXPECT_EQ(sora::sim_io::write_text_file("/nonexistent-dir/x.svg", "x", why), Status::unavailable);
}

}  // namespace
