#include "io/output_path.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace ivmesh {

void check_output_path(const std::string& command, const std::string& option, const std::string& path) {
  const std::string what = command + ": " + option + (option.empty() ? "" : " ") + path + ": ";
  if (path.empty() || path.back() == '/') throw usage_error(what + "names a folder, not a file");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw usage_error(what + "is a folder, not a file");
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  if (::stat(dir.c_str(), &st) != 0) throw usage_error(what + "folder " + dir + " does not exist");
  if (!S_ISDIR(st.st_mode)) throw usage_error(what + dir + " is not a folder");
  // The temporary file (io/atomic_file) is created in that folder, so it must be writable there.
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw usage_error(what + "folder " + dir + " is not writable (" + std::strerror(errno) + ")");
}

}  // namespace ivmesh
