#include "cli.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/error.hpp"
#include "core/version.hpp"
#include "suggest.hpp"

namespace ivmesh::cli {

Args::Args(std::string command, const std::vector<std::string>& argv, std::vector<OptionSpec> spec,
           size_t min_positional, size_t max_positional, std::string synopsis)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), spec_(std::move(spec)) {
  for (size_t i = 0; i < argv.size(); ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
      continue;
    }
    if (a.size() == 2 && a[0] == '-' && std::isalpha(static_cast<unsigned char>(a[1]))) a = "--" + long_name(a[1]);
    if (a.size() > 2 && a[0] == '-' && a[1] == '-') {
      std::string name = a.substr(2), value;
      bool inline_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      const OptionSpec* s = find(name);
      if (!s) throw unknown_option(name);
      if (s->has_value) {
        if (!inline_value) {
          if (i + 1 >= argv.size()) throw usage_error(command_ + ": option --" + name + " needs a value");
          value = argv[++i];
        }
      } else if (inline_value) {
        throw usage_error(command_ + ": option --" + name + " takes no value");
      }
      auto& slot = values_[name];
      if (!slot.empty() && !s->repeatable)
        throw usage_error(command_ + ": option --" + name + " given more than once");
      slot.push_back(value);
    } else {
      positional_.push_back(a);
    }
  }
  if (help_) return;
  if (positional_.size() < min_positional)
    throw usage_error(command_ + ": missing argument (usage: ivmesh " + synopsis_ + ")");
  if (positional_.size() > max_positional)
    throw usage_error(command_ + ": unexpected argument '" + positional_[max_positional] +
                      "' (usage: ivmesh " + synopsis_ + ")");
}

std::string Args::long_name(char short_name) const {
  for (const auto& s : spec_)
    if (s.short_name == short_name) return s.name;
  throw usage_error(command_ + ": unknown option -" + std::string(1, short_name) + " (see 'ivmesh " + command_ +
                    " --help')");
}

Error Args::unknown_option(const std::string& name) const {
  std::vector<std::string> names;
  for (const auto& s : spec_) names.push_back(s.name);
  const std::string near = closest_word(name, names);
  return usage_error(command_ + ": unknown option --" + name +
                     (near.empty() ? "" : " (did you mean --" + near + "?)") + " (see 'ivmesh " + command_ + " --help')");
}

const OptionSpec* Args::find(const std::string& name) const {
  for (const auto& s : spec_)
    if (s.name == name) return &s;
  return nullptr;
}

std::string Args::help_text() const {
  std::ostringstream o;
  o << "usage: ivmesh " << synopsis_ << "\n";
  if (!spec_.empty()) o << "options:\n";
  for (const auto& s : spec_) {
    std::string left = std::string(s.short_name ? "  -" + std::string(1, s.short_name) + ", --" : "  --") + s.name +
                       (s.has_value ? " VALUE" : "");
    if (left.size() < 28) left.resize(28, ' ');
    o << left << " " << s.help << "\n";
  }
  return o.str();
}

bool Args::has(const std::string& name) const { return values_.count(name) != 0; }

std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second.back();
}

std::vector<std::string> Args::get_all(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

nlohmann::json with_version(const nlohmann::json& report) {
  nlohmann::json j = report;
  j["ivmesh_version"] = version();
  return j;
}

double parse_double(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
    throw usage_error(what + ": expected a finite number, got '" + text + "'");
  return v;
}

int64_t parse_int(const std::string& text, const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw usage_error(what + ": expected an integer, got '" + text + "'");
  return int64_t(v);
}

std::vector<double> parse_number_list(const std::string& text, const std::string& what, size_t count) {
  std::vector<double> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) out.push_back(parse_double(item, what));
  if (out.size() != count || (!text.empty() && text.back() == ','))
    throw usage_error(what + ": expected " + std::to_string(count) + " comma-separated numbers, got '" + text + "'");
  return out;
}

double Args::get_double(const std::string& name, double fallback, double lo, double hi) const {
  if (!has(name)) return fallback;
  const double v = parse_double(get(name), "--" + name);
  if (v < lo || v > hi) {
    std::ostringstream o;
    o << "--" << name << ": " << v << " is out of range [" << lo << ", " << hi << "]";
    throw usage_error(o.str());
  }
  return v;
}

int64_t Args::get_int(const std::string& name, int64_t fallback, int64_t lo, int64_t hi) const {
  if (!has(name)) return fallback;
  const int64_t v = parse_int(get(name), "--" + name);
  if (v < lo || v > hi)
    throw usage_error("--" + name + ": " + std::to_string(v) + " is out of range [" + std::to_string(lo) +
                      ", " + std::to_string(hi) + "]");
  return v;
}

std::string Args::get_choice(const std::string& name, const std::string& fallback,
                             const std::vector<std::string>& allowed) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  std::string list;
  for (const auto& a : allowed) {
    if (a == v) return v;
    list += (list.empty() ? "" : "|") + a;
  }
  throw usage_error("--" + name + ": '" + v + "' is not one of " + list);
}

}  // namespace ivmesh::cli
