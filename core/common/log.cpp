#include "core/common/log.hpp"

#include <iostream>
#include <mutex>

namespace dt::log {
namespace {

const char* level_name(Level level) {
  switch (level) {
    case Level::debug: return "debug";
    case Level::info: return "info";
    case Level::warning: return "warning";
    case Level::error: return "error";
  }
  return "?";
}

struct State {
  std::mutex mutex;
  Level min_level = Level::warning;
  Sink sink;
};

State& state() {
  static State s;
  return s;
}

}  // namespace

Sink set_sink(Sink sink) {
  std::lock_guard<std::mutex> lock(state().mutex);
  std::swap(state().sink, sink);
  return sink;
}

void set_min_level(Level level) {
  std::lock_guard<std::mutex> lock(state().mutex);
  state().min_level = level;
}

void write(Level level, const std::string& source, const std::string& message) {
  std::lock_guard<std::mutex> lock(state().mutex);
  if (state().sink) {
    state().sink(level, source, message);
    return;
  }
  if (level < state().min_level) return;
  std::cerr << "[" << level_name(level) << "] " << source << ": " << message << "\n";
}

}  // namespace dt::log
