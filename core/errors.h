#pragma once

#include <stdexcept>
#include <string>

namespace gnm {

// Bad input from the user: a file, a flag or a value that cannot be used as given. The CLI
// reports these as one line and exits with code 2; everything else is an internal failure.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A goal the navigator declines before moving, though nothing in the input is malformed: a
// photo of no mapped place, or of several. The CLI reports it as one line and exits with 1.
class GoalRefused : public InputError {
 public:
  using InputError::InputError;
};

// A configuration file error that names where it is and what was expected:
// "robot.yaml:12: camera.fov: expected a number in (0, 200] for a fisheye camera, got 230".
class ConfigError : public InputError {
 public:
  ConfigError(std::string file, int line, std::string key, std::string expected);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string expected_;
};

}  // namespace gnm
