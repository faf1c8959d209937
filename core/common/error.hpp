// Exceptions of the host. Plugin statuses become PluginError at the adapter boundary; bad input
// becomes ConfigError or InputError with the file, key or value named in the message.
#pragma once

#include <stdexcept>
#include <string>

namespace dt {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration file that is malformed or asks for something invalid.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A data file (URDF, mesh, ...) that cannot be used.
class InputError : public Error {
 public:
  using Error::Error;
};

// A plugin call that failed; carries the plugin's status code.
class PluginError : public Error {
 public:
  PluginError(int status, const std::string& message) : Error(message), status_(status) {}
  int status() const noexcept { return status_; }

 private:
  int status_;
};

}  // namespace dt
