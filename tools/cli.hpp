// The CLI's shared pieces: option parsing with validation, and the subcommand entry points
// (one tools/cmd_<name>.cpp each). Every fault in the arguments is a usage Error (exit 2).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace ivmesh::cli {

struct OptionSpec {
  std::string name;   // without the leading "--"
  bool has_value;     // --name VALUE (or --name=VALUE) vs a flag
  std::string help;   // one line for --help
  bool repeatable = false;
  char short_name = 0;  // e.g. 'o': "-o VALUE" means "--out VALUE"
};

class Args {
 public:
  // Parses argv (after the subcommand). Throws usage Error for an unknown option, a missing value,
  // or a positional count outside [min_positional, max_positional].
  Args(std::string command, const std::vector<std::string>& argv, std::vector<OptionSpec> spec,
       size_t min_positional, size_t max_positional, std::string synopsis);

  bool help_requested() const { return help_; }
  std::string help_text() const;

  bool has(const std::string& name) const;
  std::string get(const std::string& name, const std::string& fallback = "") const;
  std::vector<std::string> get_all(const std::string& name) const;
  // Numeric getters validate syntax and range and name the option in the error.
  double get_double(const std::string& name, double fallback, double lo, double hi) const;
  int64_t get_int(const std::string& name, int64_t fallback, int64_t lo, int64_t hi) const;
  // One of the allowed words, else a usage Error listing them.
  std::string get_choice(const std::string& name, const std::string& fallback,
                         const std::vector<std::string>& allowed) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  const OptionSpec* find(const std::string& name) const;
  std::string long_name(char short_name) const;       // throws usage Error for an unknown -x
  Error unknown_option(const std::string& name) const;  // with "did you mean" when one is close
  std::string command_, synopsis_;
  std::vector<OptionSpec> spec_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
  bool help_ = false;
};

// `report` plus "ivmesh_version", which every JSON report carries.
nlohmann::json with_version(const nlohmann::json& report);

// Parses "a,b,c" into numbers; throws usage Error naming `what` on a malformed list.
std::vector<double> parse_number_list(const std::string& text, const std::string& what, size_t count);
double parse_double(const std::string& text, const std::string& what);
int64_t parse_int(const std::string& text, const std::string& what);

// Subcommands. Each returns the process exit code and throws ivmesh::Error on failure.
int cmd_info(const std::vector<std::string>& argv);
int cmd_phantom(const std::vector<std::string>& argv);
int cmd_mesh(const std::vector<std::string>& argv);
int cmd_check(const std::vector<std::string>& argv);
int cmd_bench(const std::vector<std::string>& argv);
int cmd_convert(const std::vector<std::string>& argv);
int cmd_compare(const std::vector<std::string>& argv);
int cmd_improve(const std::vector<std::string>& argv);
int cmd_spectrum(const std::vector<std::string>& argv);
int cmd_denoise(const std::vector<std::string>& argv);
int cmd_slice(const std::vector<std::string>& argv);

}  // namespace ivmesh::cli
