#include "provenance.hpp"

#include <algorithm>
#include <array>
#include <string_view>

#include "cpmsim/version.hpp"

namespace cpmsim::cli {

namespace {

// The options that name an output or choose how the work runs; each takes one value.
constexpr std::array<std::string_view, 14> kNotRecorded = {
    "--json",       "--csv",        "--report",    "--report-assets", "-o",
    "--output",     "--scenario-out", "--sizing-csv", "--moves-csv",  "--csv-dir",
    "--threads",    "--shard",      "--resume",    "--lanes"};

std::string shell_quoted(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           std::string_view("_-./:=,+@%").find(c) != std::string_view::npos;
  });
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string& command_storage() {
  static std::string command;
  return command;
}

}  // namespace

std::string recorded_command(const std::vector<std::string>& arguments) {
  std::string out = "cpmsim";
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    const std::string& a = arguments[i];
    bool skip = false;
    for (std::string_view name : kNotRecorded) {
      if (a == name) {
        skip = true;
        ++i;  // and its value
        break;
      }
      if (a.size() > name.size() && a.compare(0, name.size(), name) == 0 && a[name.size()] == '=') {
        skip = true;
        break;
      }
    }
    if (!skip) out += " " + shell_quoted(a);
  }
  return out;
}

void set_recorded_command(std::string command) { command_storage() = std::move(command); }

const std::string& recorded_command() { return command_storage(); }

nlohmann::json stamped(nlohmann::json j) {
  if (j.is_object()) {
    j["tool_version"] = version();
    j["command"] = recorded_command();
  }
  return j;
}

}  // namespace cpmsim::cli
