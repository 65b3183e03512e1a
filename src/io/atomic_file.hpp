// Safe output (DESIGN §1): data goes to a temporary file in the target's folder and is renamed over
// the target only when complete, so a failed or killed write leaves no file under the output name
// and any earlier file there intact.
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
  // Flushes, checks every write succeeded, and renames into place; throws resource Error otherwise.
  void commit();

 private:
  std::string path_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace ivmesh
