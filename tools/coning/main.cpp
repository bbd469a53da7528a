// SPDX-License-Identifier: MIT
// sora-coning: coning drift of the higher-order SORA step, as a table.
//
// For classical coning (half-angle 1 deg, ideal point samples, 1 s) it
// measures the drift rate (error angle after 1 s, rad/s) of
// ConingIntegrator<double, Order> for Order 1..4 and of the trapezoid +
// classic coning baseline, over coning frequency (1..100 Hz) x sample rate
// (200 Hz..8 kHz), and fits the exponent p of drift ~ (Omega h)^p per row
// (least squares in log-log over the sample rates whose drift is above the
// double-precision floor, 1e-13 rad/s, and with Omega h < 1).
//
//   sora-coning [--write FILE] [--float | --fixed]
// --write FILE writes the markdown (docs/coning_table.md, with --float
// docs/coning_table_float.md, with --fixed docs/coning_table_fixed.md);
// --float runs the float integrators instead of double; --fixed runs
// ConingIntegratorFixed<Order> on Q8.24 rates (update(Q rate, FixedScale
// dt); no fixed-point trapezoid baseline exists), with the exponent fitted
// above the Q8.24 rates' floor, 5e-8 rad/s. Either way a second table
// follows: every method at 1 kHz, with order 4 in float and in fixed point.
// Exit 0, or 2 for bad arguments / an unwritable file.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "sora/coning_integrator.hpp"
#include "sora/fixed/coning_integrator_fixed.hpp"
#include "sora/sim/coning_drift.hpp"

namespace {

using sora::sim::coning_drift_rad_s;
using sora::sim::ConingCase;

constexpr double kConingHz[] = {1, 2, 5, 10, 20, 50, 100};
constexpr double kRateHz[] = {200, 500, 1000, 2000, 4000, 8000};
constexpr int kRates = sizeof(kRateHz) / sizeof(kRateHz[0]);
constexpr double kFloorRadS = 1e-13;
// The fixed table's floor is its input's: Q8.24 rounds each rate by up to
// 3e-8 rad/s, and for slowly turning rates the roundings stay correlated
// over many samples, so every order drifts by 0.7..2.5e-8 rad/s at 1..5 Hz
// (the double rule fed the same Q8.24 rates does the same). The exponent
// fit uses drifts above 5e-8 rad/s.
constexpr double kFixedFloorRadS = 5e-8;

template <typename I>
double drift(const ConingCase& c) {
  I integrator;
  return coning_drift_rad_s(integrator, c);
}

template <typename T>
double drift_of(int method, const ConingCase& c) {
  switch (method) {
    case 0:
      return drift<sora::sim::TrapezoidConingBaseline<T>>(c);
    case 1:
      return drift<sora::ConingIntegrator<T, 1>>(c);
    case 2:
      return drift<sora::ConingIntegrator<T, 2>>(c);
    case 3:
      return drift<sora::ConingIntegrator<T, 3>>(c);
    default:
      return drift<sora::ConingIntegrator<T, 4>>(c);
  }
}

// ConingIntegratorFixed<Order> on Q8.24 rates (method 1..4 = order).
double drift_fixed(int order, const ConingCase& c) {
  using sora::sim::coning_drift_q_rate_rad_s;
  switch (order) {
    case 1: {
      sora::ConingIntegratorFixed<1> i;
      return coning_drift_q_rate_rad_s<24>(i, c);
    }
    case 2: {
      sora::ConingIntegratorFixed<2> i;
      return coning_drift_q_rate_rad_s<24>(i, c);
    }
    case 3: {
      sora::ConingIntegratorFixed<3> i;
      return coning_drift_q_rate_rad_s<24>(i, c);
    }
    default: {
      sora::ConingIntegratorFixed<4> i;
      return coning_drift_q_rate_rad_s<24>(i, c);
    }
  }
}

const char* const kMethodNames[] = {"trapezoid + classic coning", "order 1 (SORA)",
                                    "order 2 (linear + Bortz)", "order 3 (quadratic + Bortz)",
                                    "order 4 (cubic + Bortz)"};

// Least-squares slope of log(drift) against log(Omega h).
double fit_exponent(const double (&drifts)[kRates], double coning_hz, double floor_rad_s,
                    int& used) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  used = 0;
  for (int i = 0; i < kRates; ++i) {
    const double omega_h = 2.0 * M_PI * coning_hz / kRateHz[i];
    if (!(drifts[i] > floor_rad_s) || omega_h >= 1.0) continue;
    const double x = std::log(omega_h), y = std::log(drifts[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++used;
  }
  if (used < 2) return NAN;
  return (used * sxy - sx * sy) / (used * sxx - sx * sx);
}

// drift(method, case) for methods first..4; floor for the exponent fit.
template <typename Drift>
void print_table(std::FILE* out, Drift drift_fn, int first_method, double floor_rad_s) {
  std::fprintf(out, "| method | coning Hz |");
  for (double r : kRateHz) std::fprintf(out, " %g Hz |", r);
  std::fprintf(out, " exponent p (points) |\n|---|---|");
  for (int i = 0; i < kRates; ++i) std::fprintf(out, "---|");
  std::fprintf(out, "---|\n");
  for (int method = first_method; method < 5; ++method) {
    for (double f : kConingHz) {
      double d[kRates] = {};
      for (int i = 0; i < kRates; ++i) {
        ConingCase c;
        c.coning_hz = f;
        c.sample_rate_hz = kRateHz[i];
        d[i] = drift_fn(method, c);
      }
      int used = 0;
      const double p = fit_exponent(d, f, floor_rad_s, used);
      std::fprintf(out, "| %s | %g |", kMethodNames[method], f);
      for (double v : d) std::fprintf(out, " %.2e |", v);
      if (used >= 2) {
        std::fprintf(out, " %.2f (%d) |\n", p, used);
      } else {
        std::fprintf(out, " - |\n");
      }
    }
  }
}

// The 1 kHz column as its own table: methods side by side, double, plus
// order 4 in float and in fixed point (Q8.24 rates).
void print_1khz(std::FILE* out) {
  std::fprintf(out, "| coning Hz |");
  for (const char* name : kMethodNames) std::fprintf(out, " %s |", name);
  std::fprintf(out, " order 4, float | order 4, fixed (Q8.24 rates) |\n|---|");
  for (int i = 0; i < 7; ++i) std::fprintf(out, "---|");
  std::fprintf(out, "\n");
  for (double f : kConingHz) {
    ConingCase c;
    c.coning_hz = f;
    c.sample_rate_hz = 1000.0;
    std::fprintf(out, "| %g |", f);
    for (int method = 0; method < 5; ++method)
      std::fprintf(out, " %.2e |", drift_of<double>(method, c));
    std::fprintf(out, " %.2e | %.2e |\n", drift_of<float>(4, c), drift_fixed(4, c));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const char* path = nullptr;
  bool use_float = false;
  bool use_fixed = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--write") == 0 && i + 1 < argc) {
      path = argv[++i];
    } else if (std::strcmp(argv[i], "--float") == 0 && !use_fixed) {
      use_float = true;
    } else if (std::strcmp(argv[i], "--fixed") == 0 && !use_float) {
      use_fixed = true;
    } else {
      std::fprintf(stderr, "usage: sora-coning [--write FILE] [--float | --fixed]\n");
      return 2;
    }
  }
  std::FILE* out = stdout;
  if (path != nullptr) {
    out = std::fopen(path, "w");
    if (out == nullptr) {
      std::fprintf(stderr, "sora-coning: cannot write %s\n", path);
      return 2;
    }
    std::fprintf(out,
                 "<!-- Written by tools/coning (sora-coning --write%s); do not edit by hand. -->\n"
                 "# Coning drift table (%s)\n\n"
                 "Classical coning, half-angle 1 deg, ideal point samples, drift = error angle "
                 "after 1 s (rad/s). p: least-squares exponent of drift ~ (Omega h)^p over the "
                 "sample rates with Omega h < 1 and drift > %.0e rad/s (count in brackets).%s\n\n",
                 use_float ? " --float" : (use_fixed ? " --fixed" : ""),
                 use_float ? "float" : (use_fixed ? "fixed point, Q8.24 rates" : "double"),
                 use_fixed ? kFixedFloorRadS : kFloorRadS,
                 use_fixed ? " Rates rounded to Q8.24 rad/s and the spacing to a FixedScale; "
                             "ConingIntegratorFixed<Order>::update. No fixed-point trapezoid "
                             "baseline exists: see the double table."
                           : "");
  }
  if (use_float) {
    print_table(out, drift_of<float>, 0, kFloorRadS);
  } else if (use_fixed) {
    print_table(out, drift_fixed, 1, kFixedFloorRadS);
  } else {
    print_table(out, drift_of<double>, 0, kFloorRadS);
  }
  std::fprintf(out, "\n## 1 kHz samples (rad/s)\n\n");
  print_1khz(out);
  if (path != nullptr && std::fclose(out) != 0) return 2;
  return 0;
}
