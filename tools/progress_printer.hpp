// The CLI's progress lines on stderr (never stdout, which carries JSON and the summaries), from
// the library's ProgressFn (core/progress.hpp):
//   stderr a terminal   one line per stage, "[ivmesh] improve   42%", redrawn in place at most 10
//                       times a second, and left as "[ivmesh] improve  100%  1234 ms" when the
//                       stage ends;
//   not a terminal      one line per finished stage, the same finished form (for logs);
//   --verbose           the finished line adds what the stage made (its counters, the element counts);
//   --quiet             nothing (no sink at all).
#pragma once
#include <vector>

#include "cli.hpp"
#include "core/progress.hpp"

namespace ivmesh::cli {

// --verbose, for the commands that print progress (--quiet is each command's own).
OptionSpec verbose_option_spec();

// The sink for `args` (--quiet: an empty function; --quiet with --verbose is a usage Error naming
// `command`). On a terminal a line left open by an error or a signal is ended before its message.
ProgressFn progress_printer(const Args& args, const std::string& command);

// A stage that the command itself runs (read, write): begin now, end with its time in done().
class CliStage {
 public:
  CliStage(const ProgressFn& sink, const char* stage);
  void done(std::vector<std::pair<std::string, double>> counts = {});
  Progress& progress() { return progress_; }

 private:
  Progress progress_;
  double t0_;
};

}  // namespace ivmesh::cli
