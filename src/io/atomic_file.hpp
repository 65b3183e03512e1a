// Safe output (DESIGN §1): data goes to a temporary file in the target's folder and is renamed over
// the target only when complete, so a failed or killed write leaves no file under the output name
// and any earlier file there intact. Every open temporary is also listed where a signal handler can
// reach it: remove_open_temporaries() deletes them (the CLI calls it on SIGINT/SIGTERM), so an
// interrupted write leaves no hidden file either.
#pragma once
#include <fstream>
#include <string>

namespace ivmesh {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path, bool binary = true);  // throws resource Error if it can't open
  ~AtomicFile();                                              // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // The temporary's name, for a library that writes the file itself (HDF5); nothing may be written
  // to stream() then.
  const std::string& temp_path() const { return temp_; }
  // Flushes, checks every write succeeded, and renames into place; throws resource Error otherwise.
  void commit();

 private:
  std::string path_, temp_;
  std::ofstream out_;
  int slot_ = -1;  // this temporary's entry in the signal-safe list (-1: the list was full)
  bool committed_ = false;
};

// Unlinks every temporary an AtomicFile has open. Async-signal-safe (unlink only, no allocation,
// no locks), for signal handlers; returns how many it removed.
int remove_open_temporaries() noexcept;

}  // namespace ivmesh
