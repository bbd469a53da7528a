// SPDX-License-Identifier: MIT
// Helpers for the sora::sim_io tests: small fixture files in a temp dir.
#pragma once

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "sora/sim_io/trace.hpp"

namespace sora::sim_io::test {

/// A path under GoogleTest's temp dir, unique per test and name.
inline std::string temp_path(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string base = ::testing::TempDir();
  if (!base.empty() && base.back() != '/') base += '/';
  std::string test =
      info != nullptr ? std::string(info->test_suite_name()) + "_" + info->name() : "x";
  for (char& c : test) {
    if (c == '/') c = '_';
  }
  return base + "sora_sim_io_" + test + "_" + name;
}

/// Writes `text` to a fresh temp file and returns its path.
inline std::string write_fixture(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  return path;
}

/// The shared traces folder (tests/CMakeLists.txt defines it for every test).
inline std::string shared_traces_dir() {
  return SORA_SHARED_TRACES_DIR;
}

inline bool file_exists(const std::string& path) {
  return std::ifstream(path).good();
}

/// A source over a fixed list of samples, with an optional where() label
/// ("list.csv", line = index + 2 as if the list were a file with a header).
class ListSource final : public TraceSource {
 public:
  explicit ListSource(std::vector<TraceSample> s, bool truth = true)
      : s_(std::move(s)), truth_(truth) {}
  TraceRead next(TraceSample& out) override {
    if (i_ >= s_.size()) return TraceRead::end_of_trace;
    out = s_[i_++];
    return TraceRead::sample;
  }
  const TraceError& error() const override { return e_; }
  bool has_truth_columns() const override { return truth_; }
  TraceError where() const override { return {"list.csv", i_ + 1, 0, ""}; }
  std::string description() const override { return "list"; }

 private:
  std::vector<TraceSample> s_;
  bool truth_;
  std::size_t i_ = 0;
  TraceError e_;
};

}  // namespace sora::sim_io::test
