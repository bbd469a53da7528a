// SPDX-License-Identifier: MIT
// Helpers for the sora::sim_io tests: small fixture files in a temp dir.
#pragma once

#include <fstream>
#include <string>

#include <gtest/gtest.h>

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

}  // namespace sora::sim_io::test
