// Progress of the pipeline's stages: the one hook through which `ivmesh mesh` (and `improve`,
// `check`) print their stage lines on stderr (tools/progress_printer.*) and the Python module
// calls back. A stage emits, from the thread that runs the pipeline only: begin, any number of
// updates (the fraction of the stage's work done, non-decreasing), end (its wall time and what it
// made). Sinks do their own throttling; with no sink every call is a test and a return.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace ivmesh {

struct ProgressEvent {
  enum class Kind { begin, update, end };
  Kind kind = Kind::begin;
  std::string stage;     // "read", "classify", "octree", ..., "check", "write"
  double fraction = 0;   // of the stage's work: 0 at begin, 1 at end
  double ms = 0;         // end: the stage's wall time
  // end: what the stage made, for --verbose: its counters (MeshResult::counters that it set or
  // changed) and the mesh's element counts once there is a mesh.
  std::vector<std::pair<std::string, double>> counts;
};

using ProgressFn = std::function<void(const ProgressEvent&)>;

// What a stage calls; a null or empty ProgressFn makes every call a no-op.
class Progress {
 public:
  explicit Progress(const ProgressFn* sink = nullptr) : sink_(sink && *sink ? sink : nullptr) {}
  bool active() const { return sink_ != nullptr; }
  void begin(const std::string& stage) {
    stage_ = stage;
    fraction_ = 0;
    if (sink_) (*sink_)(ProgressEvent{ProgressEvent::Kind::begin, stage_, 0, 0, {}});
  }
  // Clamped to [0, 1] and never below the last update.
  void update(double fraction) {
    if (!sink_ || !(fraction > fraction_)) return;
    fraction_ = fraction < 1 ? fraction : 1;
    (*sink_)(ProgressEvent{ProgressEvent::Kind::update, stage_, fraction_, 0, {}});
  }
  void end(double ms, std::vector<std::pair<std::string, double>> counts = {}) {
    if (sink_) (*sink_)(ProgressEvent{ProgressEvent::Kind::end, stage_, 1, ms, std::move(counts)});
  }
  // A fraction callback for the current stage (ImproveOptions::progress, CheckOptions::progress);
  // empty when no sink is set.
  std::function<void(double)> updater() {
    if (!sink_) return {};
    return [this](double f) { update(f); };
  }

 private:
  const ProgressFn* sink_;
  std::string stage_;
  double fraction_ = 0;
};

}  // namespace ivmesh
