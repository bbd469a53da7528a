// SPDX-License-Identifier: MIT
// Contracts of the streaming trace readers (sora/sim_io/trace_reader.hpp):
// each format on small inline fixtures, every error path with its line and
// column, and the handling of duplicated rows.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim_io_test_util.hpp"
#include "sora/sim_io/trace_reader.hpp"

namespace {

using sora::Status;
using sora::sim_io::DuplicatePolicy;
using sora::sim_io::TraceError;
using sora::sim_io::TraceFormat;
using sora::sim_io::TraceRead;
using sora::sim_io::TraceReader;
using sora::sim_io::TraceSample;
using sora::sim_io::test::write_fixture;

const double kDeg = std::acos(-1.0) / 180.0;

// Reads every sample; returns the result that ended the stream.
TraceRead read_all(TraceReader& r, std::vector<TraceSample>& out) {
  TraceSample s;
  while (true) {
    const TraceRead res = r.next(s);
    if (res != TraceRead::sample) return res;
    out.push_back(s);
  }
}

// Opens a fixture and reads it to the end, expecting a row error at
// (line, column) whose message contains `fragment`.
void expect_row_error(const std::string& text, std::uint64_t line, std::uint32_t column,
                      const std::string& fragment, TraceFormat format = TraceFormat::auto_detect,
                      DuplicatePolicy dup = DuplicatePolicy::drop) {
  const std::string path = write_fixture("trace.csv", text);
  TraceReader r;
  ASSERT_EQ(r.open(path, format, dup), Status::ok) << r.error().to_string();
  std::vector<TraceSample> samples;
  ASSERT_EQ(read_all(r, samples), TraceRead::error) << "expected an error in:\n" << text;
  const TraceError& e = r.error();
  EXPECT_EQ(e.file, path);
  EXPECT_EQ(e.line, line) << e.to_string();
  EXPECT_EQ(e.column, column) << e.to_string();
  EXPECT_NE(e.message.find(fragment), std::string::npos) << e.to_string();
  TraceSample s;
  EXPECT_EQ(r.next(s), TraceRead::error) << "an error stops the stream for good";
}

void expect_header_error(const std::string& text, std::uint32_t column, const std::string& fragment,
                         TraceFormat format = TraceFormat::auto_detect) {
  const std::string path = write_fixture("trace.csv", text);
  TraceReader r;
  EXPECT_EQ(r.open(path, format), Status::invalid_argument) << text;
  EXPECT_EQ(r.error().line, 1u) << r.error().to_string();
  EXPECT_EQ(r.error().column, column) << r.error().to_string();
  EXPECT_NE(r.error().message.find(fragment), std::string::npos) << r.error().to_string();
}

// ---------------------------------------------------------------------------
// Formats
// ---------------------------------------------------------------------------

TEST(TraceReaderCsv, ReadsSecondsRadPerSecondAndTruth) {
  const std::string path = write_fixture("t.csv",
                                         "t_s,gx,gy,gz,qw,qx,qy,qz\n"
                                         "10.0,0.1,-0.2,0.3,1,0,0,0\n"
                                         "10.5,0.4,0.5,0.6,nan,nan,nan,nan\n"
                                         "11.0,3.9e-19,0,1,0,0,0,1.002\n");
  TraceReader r;
  ASSERT_EQ(r.open(path), Status::ok) << r.error().to_string();
  EXPECT_EQ(r.format(), TraceFormat::csv);
  EXPECT_TRUE(r.has_truth_columns());
  std::vector<TraceSample> s;
  ASSERT_EQ(read_all(r, s), TraceRead::end_of_trace) << r.error().to_string();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(r.start_time_s(), 10.0);
  EXPECT_EQ(s[0].t_s, 0.0);
  EXPECT_EQ(s[1].t_s, 0.5);
  EXPECT_EQ(s[2].t_s, 1.0);
  EXPECT_EQ(s[0].rate_rad_s.y, -0.2);
  EXPECT_TRUE(s[0].has_truth);
  EXPECT_FALSE(s[1].has_truth) << "four nan are a truth gap";
  EXPECT_TRUE(s[2].has_truth);
  EXPECT_DOUBLE_EQ(s[2].truth.z, 1.0) << "truth is normalised";
  EXPECT_EQ(r.stats().truth_samples, 2u);
  EXPECT_EQ(r.stats().truth_gaps, 1u);
}

TEST(TraceReaderCsv, TimeUnitsAndColumnOrder) {
  struct Case {
    const char* name;
    const char* t1;
    double dt_s;
  } cases[] = {{"t_ms", "2.5", 2.5e-3},
               {"time_us", "2500", 2.5e-3},
               {"timestamp_ns", "2500000", 2.5e-3},
               {"time (ms)", "2.5", 2.5e-3},
               {"t [s]", "0.0025", 2.5e-3},
               {"t_\xC2\xB5s", "2500", 2.5e-3}};
  for (const Case& c : cases) {
    const std::string path = write_fixture(
        "t.csv", std::string("gz,gy,") + c.name + ",extra,gx\n1,2,0,x,3\n4,5," + c.t1 + ",y,6\n");
    TraceReader r;
    ASSERT_EQ(r.open(path), Status::ok) << c.name << ": " << r.error().to_string();
    std::vector<TraceSample> s;
    ASSERT_EQ(read_all(r, s), TraceRead::end_of_trace) << c.name << ": " << r.error().to_string();
    ASSERT_EQ(s.size(), 2u);
    EXPECT_NEAR(s[1].t_s, c.dt_s, 1e-15) << c.name;
    EXPECT_EQ(s[1].rate_rad_s.x, 6.0) << c.name;
    EXPECT_EQ(s[1].rate_rad_s.z, 4.0) << c.name;
    EXPECT_FALSE(r.has_truth_columns());
  }
}

TEST(TraceReaderCsv, RatesInDegreesPerSecond) {
  const std::string path =
      write_fixture("t.csv", "t_s,gx_dps,gy (deg/s),gyro_z_deg_s\n0,90,-180,45\n0.01,0,0,0\n");
  TraceReader r;
  ASSERT_EQ(r.open(path), Status::ok) << r.error().to_string();
  std::vector<TraceSample> s;
  ASSERT_EQ(read_all(r, s), TraceRead::end_of_trace);
  EXPECT_DOUBLE_EQ(s[0].rate_rad_s.x, 90 * kDeg);
  EXPECT_DOUBLE_EQ(s[0].rate_rad_s.y, -180 * kDeg);
  EXPECT_DOUBLE_EQ(s[0].rate_rad_s.z, 45 * kDeg);
}

TEST(TraceReaderEuroc, ReadsIntegerNanosecondsWithoutLosingPrecision) {
  // EuRoC MH_01 style: 19-digit stamps 5 ms apart; as doubles they would be
  // ~256 ns apart from the truth, differenced as integers they are exact.
  const std::string path = write_fixture(
      "data.csv",
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
      "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\r\n"
      "1403636579758555392,-0.099134701513277898,0.14730578886832138,0.02722713633111154,"
      "8.1476917083333333,-0.37592158333333331,-2.4026292499999999\r\n"
      "1403636579763555584,-0.099134701513277898,0.14032447186034408,0.029321531433504733,"
      "8.033280791666666,-0.40861041666666664,-2.4026292499999999\r\n");
  TraceReader r;
  ASSERT_EQ(r.open(path), Status::ok) << r.error().to_string();
  EXPECT_EQ(r.format(), TraceFormat::euroc);
  std::vector<TraceSample> s;
  ASSERT_EQ(read_all(r, s), TraceRead::end_of_trace) << r.error().to_string();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].t_s, 5000192e-9);
  EXPECT_NEAR(r.start_time_s(), 1403636579.758555392, 1e-6);
  EXPECT_EQ(s[1].rate_rad_s.z, 0.029321531433504733);
}

TEST(TraceReaderXio, ReadsDegreesPerSecondAndIgnoresOtherSensors) {
  const std::string path = write_fixture(
      "x.csv",
      "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
      "Accelerometer Y (g),Accelerometer Z (g)\n"
      "0,-0.1428319,-0.7708032,-0.2320606,-0.4937814,0.2420433,0.8312204\n"
      "0.007531643,0.04228127,-0.7108852,-0.1710764,-0.4918555,0.2376524,0.8331317\n");
  TraceReader r;
  ASSERT_EQ(r.open(path), Status::ok) << r.error().to_string();
  EXPECT_EQ(r.format(), TraceFormat::xio);
  std::vector<TraceSample> s;
  ASSERT_EQ(read_all(r, s), TraceRead::end_of_trace);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[1].rate_rad_s.y, -0.7108852 * kDeg);
  EXPECT_EQ(s[1].t_s, 0.007531643);
}

TEST(TraceReader, ForcedFormatMustMatchTheHeader) {
  expect_header_error("t_s,gx,gy,gz\n0,1,2,3\n", 0, "missing column: time", TraceFormat::euroc);
  expect_header_error("t_s,gx,gy,gz\n0,1,2,3\n", 0, "missing column: time", TraceFormat::xio);
  const std::string path = write_fixture("t.csv", "t_s,gx,gy,gz\n0,1,2,3\n");
  TraceReader r;
  EXPECT_EQ(r.open(path, TraceFormat::csv), Status::ok);
  EXPECT_EQ(r.open(path, TraceFormat::csv), Status::failed_precondition) << "one trace per reader";
}

TEST(TraceReader, FormatNamesRoundTrip) {
  for (const TraceFormat f :
       {TraceFormat::auto_detect, TraceFormat::csv, TraceFormat::euroc, TraceFormat::xio}) {
    TraceFormat back = TraceFormat::csv;
    EXPECT_TRUE(sora::sim_io::parse_trace_format(sora::sim_io::to_string(f), back));
    EXPECT_EQ(back, f);
  }
  TraceFormat out = TraceFormat::csv;
  EXPECT_FALSE(sora::sim_io::parse_trace_format("tum", out));
}

// ---------------------------------------------------------------------------
// Header errors
// ---------------------------------------------------------------------------

TEST(TraceReaderErrors, EmptyFile) {
  const std::string path = write_fixture("empty.csv", "");
  TraceReader r;
  EXPECT_EQ(r.open(path), Status::invalid_argument);
  EXPECT_EQ(r.error().line, 1u);
  EXPECT_NE(r.error().message.find("empty file"), std::string::npos) << r.error().to_string();
}

TEST(TraceReaderErrors, HeaderOnly) {
  expect_row_error("t_s,gx,gy,gz\n", 2, 0, "no data");
  expect_row_error("t_s,gx,gy,gz\n\n\n", 2, 0, "no data");
}

TEST(TraceReaderErrors, MissingColumns) {
  expect_header_error("gx,gy,gz\n", 0, "missing column: time");
  expect_header_error("t_s,gx,gz\n", 0, "missing column: rate about y");
  expect_header_error("t_s,gx,gy,gz,qw,qx,qy\n", 0, "missing column: qz");
}

TEST(TraceReaderErrors, UnknownUnits) {
  expect_header_error("t,gx,gy,gz\n", 1, "has no unit");
  expect_header_error("gx,gy,gz,time_min\n", 4, "unknown unit 'min'");
  expect_header_error("t_s,gx_rpm,gy,gz\n", 2, "unknown unit 'rpm'");
  expect_header_error("t_s,gx,gy (deg/h),gz\n", 3, "unknown unit 'deg/h'");
}

TEST(TraceReaderErrors, DuplicatedColumn) {
  expect_header_error("t_s,gx,gy,gz,gx_dps\n", 5, "second rate column");
  expect_header_error("t_s,gx,gy,gz,t_ms\n", 5, "second time column");
}

TEST(TraceReaderErrors, FileThatCannotBeOpened) {
  TraceReader r;
  EXPECT_EQ(r.open(sora::sim_io::test::temp_path("does_not_exist.csv")), Status::unavailable);
  EXPECT_NE(r.error().to_string().find("cannot open"), std::string::npos);
}

// ---------------------------------------------------------------------------
// Row errors: line and column of the offending field
// ---------------------------------------------------------------------------

TEST(TraceReaderErrors, BadNumber) {
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n0.1,1,2x,3\n", 3, 3, "not a number: '2x'");
  expect_row_error("t_s,gx,gy,gz\n0,1,,3\n", 2, 3, "empty field");
  expect_row_error("t_s,gx,gy,gz\nzero,1,2,3\n", 2, 1, "not a number");
}

TEST(TraceReaderErrors, NonFiniteRateOrTime) {
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n0.1,nan,2,3\n", 3, 2, "not a finite number");
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n0.1,1,2,inf\n", 3, 4, "not a finite number");
  expect_row_error("t_s,gx,gy,gz\ninf,1,2,3\n", 2, 1, "not finite");
}

TEST(TraceReaderErrors, WrongColumnCount) {
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n0.1,1,2\n", 3, 4, "row has 3 fields, the header has 4");
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3,4\n", 2, 5, "row has 5 fields");
}

TEST(TraceReaderErrors, NonMonotonicTime) {
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n0.2,1,2,3\n0.1,1,2,3\n", 4, 1, "time goes backwards");
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n0,1,2,4\n", 3, 1, "time does not advance");
}

TEST(TraceReaderErrors, BadTruth) {
  expect_row_error("t_s,gx,gy,gz,qw,qx,qy,qz\n0,1,2,3,1,nan,0,0\n", 2, 6, "partly nan");
  expect_row_error("t_s,gx,gy,gz,qw,qx,qy,qz\n0,1,2,3,0.5,0,0,0\n", 2, 5, "not unit");
}

TEST(TraceReaderErrors, BlankLineInsideTheData) {
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n\n0.1,1,2,3\n", 3, 1, "empty line");
}

TEST(TraceReaderErrors, MessageNamesFileLineAndColumn) {
  const TraceError e{"trace.csv", 12, 3, "not a number: 'x'"};
  EXPECT_EQ(e.to_string(), "trace.csv:12:3: not a number: 'x'");
  EXPECT_EQ((TraceError{"a.csv", 0, 0, "cannot open"}).to_string(), "a.csv: cannot open");
  EXPECT_EQ((TraceError{"a.csv", 2, 0, "empty line"}).to_string(), "a.csv:2: empty line");
}

// ---------------------------------------------------------------------------
// Duplicates, line endings, trailing blank lines
// ---------------------------------------------------------------------------

TEST(TraceReaderDuplicates, IdenticalRowsAreDroppedAndCounted) {
  const std::string text =
      "t_s,gx,gy,gz\n0,1,2,3\n0.01,1,2,3\n0.01,1,2,3\n0.01,1,2,3\n0.02,4,5,6\n";
  const std::string path = write_fixture("d.csv", text);
  TraceReader r;
  ASSERT_EQ(r.open(path), Status::ok);
  std::vector<TraceSample> s;
  ASSERT_EQ(read_all(r, s), TraceRead::end_of_trace) << r.error().to_string();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(r.stats().data_rows, 5u);
  EXPECT_EQ(r.stats().duplicate_rows, 2u);
  EXPECT_EQ(r.stats().repeated_rates, 1u)
      << "0.01 repeats the rates of 0: a sample, not a duplicate";
  EXPECT_EQ(s[2].t_s, 0.02);
  EXPECT_DOUBLE_EQ(r.stats().min_dt_s, 0.01);
}

TEST(TraceReaderDuplicates, StrictPolicyRejectsThem) {
  expect_row_error("t_s,gx,gy,gz\n0,1,2,3\n0,1,2,3\n", 3, 1, "duplicated row",
                   TraceFormat::auto_detect, DuplicatePolicy::error);
}

TEST(TraceReader, CrlfByteOrderMarkAndTrailingBlankLines) {
  const std::string path =
      write_fixture("c.csv", "\xEF\xBB\xBFt_s,gx,gy,gz\r\n0,1,2,3\r\n0.5,1,2,3\r\n\r\n\n");
  TraceReader r;
  ASSERT_EQ(r.open(path), Status::ok) << r.error().to_string();
  std::vector<TraceSample> s;
  EXPECT_EQ(read_all(r, s), TraceRead::end_of_trace) << r.error().to_string();
  EXPECT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(r.progress(), 1.0);
}

// The real case: x-io's short_walk.csv has 205 rows repeating the previous
// row exactly (time and values).
TEST(TraceReaderShared, XioShortWalkDuplicatesAreCounted) {
  const std::string path = sora::sim_io::test::shared_traces_dir() + "/xio/short_walk.csv";
  if (!sora::sim_io::test::file_exists(path)) {
    GTEST_SKIP() << "shared traces not found (" << path
                 << "): the trace tests need ../shared/traces beside the repository";
  }
  TraceReader r;
  ASSERT_EQ(r.open(path), Status::ok) << r.error().to_string();
  EXPECT_EQ(r.format(), TraceFormat::xio);
  TraceSample s;
  TraceRead res;
  while ((res = r.next(s)) == TraceRead::sample) {
  }
  ASSERT_EQ(res, TraceRead::end_of_trace) << r.error().to_string();
  EXPECT_EQ(r.stats().duplicate_rows, 205u);
  EXPECT_EQ(r.stats().samples + 205u, r.stats().data_rows);
  EXPECT_GT(r.stats().min_dt_s, 0.0);
}

}  // namespace
