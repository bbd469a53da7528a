// SPDX-License-Identifier: MIT
// sora-verify: the SORA paper's numerical check, on the command line.
// All the work is in sora_verify_lib; this file only connects it to argv and
// the standard streams. Usage and exit codes: --help, docs/sora_verify.md.
#include <cstdio>
#include <string>
#include <vector>

#include "sora_verify/options.hpp"
#include "sora_verify/report.hpp"
#include "sora_verify/sequences.hpp"

int main(int argc, char** argv) {
  using namespace sora::verify;
  const std::vector<std::string> args(argv + 1, argv + argc);
  const ParseResult parsed = parse_arguments(args);
  if (parsed.outcome == ParseOutcome::help) {
    std::fputs(usage_text().c_str(), stdout);
    return exit_ok;
  }
  if (parsed.outcome == ParseOutcome::usage_error) {
    std::fprintf(stderr, "sora-verify: %s\n", parsed.error.c_str());
    std::fputs("usage: sora-verify [--phi X,Y,Z] [--n N] [--table | --no-table] ...; see --help\n",
               stderr);
    return exit_usage;
  }
  const Options& opt = parsed.options;
  std::fputs(format_example(example_run(opt.phi_rad, opt.n)).c_str(), stdout);
  std::fflush(stdout);  // the table takes a few seconds; show the first part now
  if (opt.table) {
    const BodyStep step =
        opt.literal_body_table ? BodyStep::axis_rodrigues : BodyStep::post_multiplied;
    std::fputs("\n", stdout);
    std::fputs(format_table(convergence_table(opt.phi_rad, 7, step)).c_str(), stdout);
  }
  return exit_ok;
}
