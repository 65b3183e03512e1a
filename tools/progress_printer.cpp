#include "progress_printer.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "core/error.hpp"
#include "interrupt.hpp"

namespace ivmesh::cli {

namespace {

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string counts_text(const std::vector<std::pair<std::string, double>>& counts) {
  std::string s;
  for (const auto& [k, v] : counts) {
    char b[64];
    if (v == std::floor(v) && std::fabs(v) < 9e15)
      std::snprintf(b, sizeof b, "%lld", (long long)v);
    else
      std::snprintf(b, sizeof b, "%.4g", v);
    s += (s.empty() ? "  " : ", ") + k + " " + b;
  }
  return s;
}

constexpr double kRedrawMs = 100;  // at most 10 redraws a second

class Printer {
 public:
  Printer(bool tty, bool verbose) : tty_(tty), verbose_(verbose) {}
  ~Printer() {
    if (open_) finish_open_line();  // an error or exception left a stage running: end its line
  }
  void operator()(const ProgressEvent& e) {
    using K = ProgressEvent::Kind;
    if (e.kind == K::end) {
      char b[96];
      std::snprintf(b, sizeof b, "[ivmesh] %-15s 100%% %8.0f ms", e.stage.c_str(), e.ms);
      draw(std::string(b) + (verbose_ ? counts_text(e.counts) : ""));
      std::fputc('\n', stderr);
      std::fflush(stderr);
      open_ = false;
      set_stderr_line_open(false);
      return;
    }
    if (!tty_) return;
    const double t = now_ms();
    if (e.kind == K::update && t - last_draw_ < kRedrawMs) return;
    char b[96];
    std::snprintf(b, sizeof b, "[ivmesh] %-15s %3d%%", e.stage.c_str(), int(std::floor(e.fraction * 100)));
    draw(b);
    std::fflush(stderr);
    last_draw_ = t;
    open_ = true;
    set_stderr_line_open(true);
  }

 private:
  // On a terminal the line is rewritten from its start, padded over what was there before.
  void draw(const std::string& line) {
    if (tty_ && open_) {
      std::fputc('\r', stderr);
      std::fputs(line.c_str(), stderr);
      for (size_t i = line.size(); i < shown_; ++i) std::fputc(' ', stderr);
    } else {
      std::fputs(line.c_str(), stderr);
    }
    shown_ = line.size();
  }
  void finish_open_line() {
    std::fputc('\n', stderr);
    std::fflush(stderr);
    set_stderr_line_open(false);
  }
  bool tty_, verbose_;
  bool open_ = false;   // a running stage's line is on the terminal, not ended
  size_t shown_ = 0;    // its length
  double last_draw_ = -1e300;
};

}  // namespace

OptionSpec verbose_option_spec() {
  return {"verbose", false, "progress lines on stderr also give each stage's counts"};
}

ProgressFn progress_printer(const Args& args, const std::string& command) {
  if (args.has("quiet") && args.has("verbose"))
    throw usage_error(command + ": --quiet and --verbose contradict each other");
  if (args.has("quiet")) return {};
  auto p = std::make_shared<Printer>(::isatty(2) == 1, args.has("verbose"));
  return [p](const ProgressEvent& e) { (*p)(e); };
}

CliStage::CliStage(const ProgressFn& sink, const char* stage) : progress_(&sink), t0_(now_ms()) {
  progress_.begin(stage);
}

void CliStage::done(std::vector<std::pair<std::string, double>> counts) { progress_.end(now_ms() - t0_, std::move(counts)); }

}  // namespace ivmesh::cli
