// SPDX-License-Identifier: MIT
// Outputs never destroy anything (sora/sim_io/output_file.hpp): a file is
// in place only once complete, an earlier result survives a failed run, and
// an output that is the input (or another output) is refused.
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim_io_test_util.hpp"
#include "sora/sim_io/output_file.hpp"
#include "sora/sim_io/outputs.hpp"
#include "sora/sim_io/trace_reader.hpp"

namespace {

using sora::Status;
using sora::sim_io::check_distinct_files;
using sora::sim_io::NamedFile;
using sora::sim_io::OutputFile;
using sora::sim_io::test::file_exists;
using sora::sim_io::test::temp_path;
using sora::sim_io::test::write_fixture;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Files in the directory of `path` whose name starts with its base name and
// contains ".sora-tmp-": leftovers of a temporary file.
int leftovers(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  const std::string dir = path.substr(0, slash);
  const std::string prefix = path.substr(slash + 1) + ".sora-tmp-";
  int n = 0;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) n += std::string(e->d_name).rfind(prefix, 0) == 0;
    ::closedir(d);
  }
  return n;
}

TEST(OutputFile, AppearsOnlyOnCommit) {
  const std::string path = temp_path("out.txt");
  ::unlink(path.c_str());
  std::string why;
  OutputFile f;
  ASSERT_EQ(f.open(path, why), Status::ok) << why;
  std::fputs("hello\n", f.file());
  EXPECT_FALSE(file_exists(path)) << "nothing in place before commit";
  ASSERT_EQ(f.commit(why), Status::ok) << why;
  EXPECT_EQ(slurp(path), "hello\n");
  EXPECT_EQ(leftovers(path), 0);
}

TEST(OutputFile, AFailedRunKeepsTheEarlierResultAndLeavesNoPartialFile) {
  const std::string path = write_fixture("earlier.txt", "earlier result\n");
  {
    std::string why;
    OutputFile f;
    ASSERT_EQ(f.open(path, why), Status::ok) << why;
    for (int i = 0; i < 100000; ++i) std::fputs("partial row\n", f.file());
    // no commit: the run failed
  }
  EXPECT_EQ(slurp(path), "earlier result\n");
  EXPECT_EQ(leftovers(path), 0);
}

TEST(OutputFile, ASymlinkedDestinationReplacesItsTargetAndKeepsTheLink) {
  const std::string target = write_fixture("target.txt", "old\n");
  const std::string link = temp_path("link.txt");
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  std::string why;
  OutputFile f;
  ASSERT_EQ(f.open(link, why), Status::ok) << why;
  std::fputs("new\n", f.file());
  ASSERT_EQ(f.commit(why), Status::ok) << why;
  struct stat st {};
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_EQ(slurp(target), "new\n");
}

TEST(OutputFile, ADeviceIsWrittenDirectly) {
  std::string why;
  OutputFile f;
  ASSERT_EQ(f.open("/dev/null", why), Status::ok) << why;
  std::fputs("x", f.file());
  EXPECT_EQ(f.commit(why), Status::ok) << why;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null must not be replaced by a file";
}

TEST(OutputFile, AWriteFailureIsReportedAndNothingIsPutInPlace) {
  std::string why;
  OutputFile f;
  ASSERT_EQ(f.open("/dev/full", why), Status::ok) << why;
  for (int i = 0; i < 10000; ++i) std::fputs("0123456789", f.file());
  EXPECT_EQ(f.commit(why), Status::unavailable);
  EXPECT_NE(why.find("write failed"), std::string::npos) << why;
}

TEST(CheckDistinctFiles, RefusesAnOutputThatIsTheInputOrAnotherOutput) {
  const std::string in = write_fixture("in.csv", "t_s,gx,gy,gz\n");
  const std::string link = temp_path("in_link.csv");
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink(in.c_str(), link.c_str()), 0);
  const std::string hard = temp_path("in_hard.csv");
  ::unlink(hard.c_str());
  ASSERT_EQ(::link(in.c_str(), hard.c_str()), 0);
  const std::string out = temp_path("not_yet.csv");
  ::unlink(out.c_str());
  const std::string dir = in.substr(0, in.rfind('/'));
  const std::string out_again = dir + "/./" + out.substr(out.rfind('/') + 1);

  std::string why;
  EXPECT_EQ(check_distinct_files({{"--trace", in, false}, {"--csv", in, true}}, why),
            Status::invalid_argument);
  EXPECT_NE(why.find("--csv"), std::string::npos);
  EXPECT_NE(why.find("destroy the input"), std::string::npos) << why;
  EXPECT_EQ(check_distinct_files({{"--trace", in, false}, {"--svg", link, true}}, why),
            Status::invalid_argument)
      << "through a symlink";
  EXPECT_EQ(check_distinct_files({{"--trace", in, false}, {"--tum", hard, true}}, why),
            Status::invalid_argument)
      << "through a hard link";
  EXPECT_EQ(check_distinct_files(
                {{"--trace", in, false}, {"--csv", out, true}, {"--tum", out_again, true}}, why),
            Status::invalid_argument)
      << "two outputs, one file that does not exist yet";
  EXPECT_NE(why.find("--tum"), std::string::npos) << why;
  EXPECT_EQ(check_distinct_files({{"--trace", in, false},
                                  {"--csv", out, true},
                                  {"--svg", "/dev/null", true},
                                  {"--tum", "/dev/null", true}},
                                 why),
            Status::ok)
      << why;
}

TEST(WriteTraceCsv, ASourceErrorLeavesNoFile) {
  sora::sim_io::TraceReader reader;
  ASSERT_EQ(reader.open_buffer("t_s,gx,gy,gz\n0,0,0,0\n0.001,0,0,0\n0.002,x,0,0\n", "bad.csv"),
            Status::ok);
  const std::string path = temp_path("copy.csv");
  ::unlink(path.c_str());
  std::uint64_t rows = 0;
  std::string why;
  EXPECT_EQ(write_trace_csv(reader, path, rows, why), Status::invalid_argument);
  EXPECT_NE(why.find("bad.csv:4:2"), std::string::npos) << why;
  EXPECT_FALSE(file_exists(path)) << "no partial file";
  EXPECT_EQ(leftovers(path), 0);
}

}  // namespace
