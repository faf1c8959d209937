// The host's log: plugins reach it through dt_host_services.log. Tests install a sink to count
// engine warnings (a warning is a test failure in the conformance suites).
#pragma once

#include <functional>
#include <string>

namespace dt::log {

enum class Level { debug = 0, info = 1, warning = 2, error = 3 };

using Sink = std::function<void(Level, const std::string& source, const std::string& message)>;

// Replaces the sink (the default writes warnings and errors to stderr); returns the previous one.
Sink set_sink(Sink sink);
void write(Level level, const std::string& source, const std::string& message);
void set_min_level(Level level);

}  // namespace dt::log
