// SPDX-License-Identifier: MIT
// No-harm check of the higher-order step on recorded gyro data (BROAD,
// ../shared/traces/broad, CC BY 4.0; Laidig et al., Data 6(7):72, 2021).
// At these rates sensor error dominates (README of the traces: ~2-4 deg),
// so this only checks that ConingIntegrator<double, 4> is not worse against
// the optical truth than single-sample SORA on the same samples, and the
// same for the fixed-point pair (ConingIntegratorFixed<4> against
// SoraIntegratorFixed, both on the rates rounded to Q8.24).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sora/coning_integrator.hpp"
#include "sora/fixed/coning_integrator_fixed.hpp"
#include "sora/fixed/integrator_fixed.hpp"
#include "sora/integrator.hpp"
#include "sora/rotation.hpp"

namespace sora {
namespace {

struct Row {
  Vec3<double> gyro;
  Quat<double> truth;  // nan where tracking was lost
};

bool read_trace(const std::string& path, std::vector<Row>& rows) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  std::getline(in, line);  // header t_s,gx,gy,gz,qw,qx,qy,qz
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    double v[8] = {};
    std::string cell;
    for (double& x : v) {
      if (!std::getline(ss, cell, ',')) return false;
      x = std::strtod(cell.c_str(), nullptr);  // "nan" parses as NaN
    }
    rows.push_back({{v[1], v[2], v[3]}, {v[4], v[5], v[6], v[7]}});
  }
  return !rows.empty();
}

struct Errors {
  double final_rad = 0, max_rad = 0, sum_sq = 0;
  int count = 0;
  void add(double e) {
    final_rad = e;
    if (e > max_rad) max_rad = e;
    sum_sq += e * e;
    ++count;
  }
  double rms() const { return std::sqrt(sum_sq / count); }
};

struct Trace {
  const char* file;
  Vec3<double> rest_bias;  // opening-rest bias, from the traces' README
};

TEST(ConingTraces, HigherOrderIsNoWorseThanSingleSampleAgainstTruth) {
  const std::string dir = std::string(SORA_SHARED_TRACES_DIR) + "/broad/";
  const Trace traces[] = {
      {"05_undisturbed_slow_rotation_with_breaks_B.csv", {0.00338157, 0.00208505, -0.00400329}},
      {"10_undisturbed_slow_translation_A.csv", {-0.00178581, -0.000314846, 0.00205227}}};
  constexpr double dt = 0.0035;  // 2000/7 Hz exactly
  for (const Trace& t : traces) {
    std::vector<Row> rows;
    if (!read_trace(dir + t.file, rows)) {
      GTEST_SKIP() << "shared traces not found at " << dir << t.file
                   << " (CI has them at ../shared/traces); no-harm check skipped";
    }
    std::size_t j = 3;  // first valid truth row with three samples before it
    while (j < rows.size() && !is_finite(rows[j].truth)) ++j;
    ASSERT_LT(j + 1000, rows.size()) << t.file;
    auto rate = [&](std::size_t k) { return rows[k].gyro - t.rest_bias; };

    using RateQ = Q<std::int32_t, 24>;
    auto rate_q = [&](std::size_t k) { return vec3_cast<RateQ>(rate(k)); };
    const FixedScale dt_fixed = FixedScale::from_double(dt);

    SoraIntegrator<double> sora(rows[j].truth);
    ConingIntegrator<double, 4> coning;
    SoraIntegratorFixed sora_fixed;
    sora_fixed.reset_to(rows[j].truth);
    ConingIntegratorFixed<4> coning_fixed;
    for (std::size_t k = j - 3; k <= j; ++k) {
      ASSERT_EQ(coning.update(rate(k), dt), Status::ok);
      ASSERT_EQ(coning_fixed.update(rate_q(k), dt_fixed), Status::ok);
    }
    coning.set_orientation(rows[j].truth);  // history primed, attitude at t_j
    coning_fixed.set_orientation_to(rows[j].truth);
    Errors e_sora, e_coning, e_sora_fixed, e_coning_fixed;
    for (std::size_t k = j; k + 1 < rows.size(); ++k) {
      ASSERT_EQ(sora.update(rate(k), dt), Status::ok);        // now at t_{k+1}
      ASSERT_EQ(coning.update(rate(k + 1), dt), Status::ok);  // now at t_{k+1}
      ASSERT_EQ(sora_fixed.update(rate_q(k), dt_fixed), Status::ok);
      ASSERT_EQ(coning_fixed.update(rate_q(k + 1), dt_fixed), Status::ok);
      const Quat<double>& truth = rows[k + 1].truth;
      if (!is_finite(truth)) continue;
      e_sora.add(angle_between(sora.orientation(), truth));
      e_coning.add(angle_between(coning.orientation(), truth));
      e_sora_fixed.add(angle_between(sora_fixed.orientation_as<double>(), truth));
      e_coning_fixed.add(angle_between(coning_fixed.orientation_as<double>(), truth));
    }
    const double deg = 180.0 / 3.14159265358979323846;
    std::printf("  %s: final/max/rms deg  SORA %.3f/%.3f/%.3f  order 4 %.3f/%.3f/%.3f\n", t.file,
                e_sora.final_rad * deg, e_sora.max_rad * deg, e_sora.rms() * deg,
                e_coning.final_rad * deg, e_coning.max_rad * deg, e_coning.rms() * deg);
    std::printf("  %s (fixed, Q8.24): SORA %.3f/%.3f/%.3f  order 4 %.3f/%.3f/%.3f\n", t.file,
                e_sora_fixed.final_rad * deg, e_sora_fixed.max_rad * deg, e_sora_fixed.rms() * deg,
                e_coning_fixed.final_rad * deg, e_coning_fixed.max_rad * deg,
                e_coning_fixed.rms() * deg);
    // No harm: within 0.1 % (both are dominated by the sensor's 2-4 deg).
    EXPECT_LE(e_coning.rms(), e_sora.rms() * 1.001) << t.file;
    EXPECT_LE(e_coning.final_rad, e_sora.final_rad * 1.001) << t.file;
    EXPECT_LE(e_coning.max_rad, e_sora.max_rad * 1.001) << t.file;
    EXPECT_LE(e_coning_fixed.rms(), e_sora_fixed.rms() * 1.001) << t.file;
    EXPECT_LE(e_coning_fixed.final_rad, e_sora_fixed.final_rad * 1.001) << t.file;
    EXPECT_LE(e_coning_fixed.max_rad, e_sora_fixed.max_rad * 1.001) << t.file;
  }
}

}  // namespace
}  // namespace sora
