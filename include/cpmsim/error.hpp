#pragma once
/// \file error.hpp
/// The one exception type of the library: bad user input (scenario files, CLI, API arguments).
/// The per-step loop never throws; it reports a status instead (see status.hpp).

#include <stdexcept>
#include <string>

namespace cpmsim {

/// Invalid user input. The message names the source (file:line:col where known), the key, the
/// value and what was expected, e.g. "scenario.toml:3:6: robot.L1 = -0.5: must be > 0".
/// `key` is the dotted name of the offending input ("simulation.dt") when there is one, so that
/// a caller holding the source file can prefix the message with its line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message, std::string key = {})
      : std::runtime_error(message), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

}  // namespace cpmsim
