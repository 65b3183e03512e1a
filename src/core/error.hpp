// One error type for the whole library (DESIGN §1): a kind that decides the CLI's exit code, and a
// message that names the file or option and the fault.
#pragma once
#include <stdexcept>
#include <string>

namespace ivmesh {

enum class ErrorKind { usage, input, resource, device, internal };

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

inline Error usage_error(const std::string& m) { return Error(ErrorKind::usage, m); }
inline Error input_error(const std::string& m) { return Error(ErrorKind::input, m); }
inline Error resource_error(const std::string& m) { return Error(ErrorKind::resource, m); }
inline Error device_error(const std::string& m) { return Error(ErrorKind::device, m); }
inline Error internal_error(const std::string& m) { return Error(ErrorKind::internal, m); }

// CLI exit code for an error kind: 2 for usage/input, 3 for resource/device/internal.
inline int exit_code_for(ErrorKind k) {
  return (k == ErrorKind::usage || k == ErrorKind::input) ? 2 : 3;
}

}  // namespace ivmesh
