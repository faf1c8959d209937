// Helpers shared by the tests: the plugin host over the build tree, and a log sink that counts
// engine warnings (any warning fails a physics test, as in MuJoCo's own test fixture).
#pragma once

#include <memory>
#include <string>

#include "core/common/log.hpp"
#include "core/host/plugin_host.hpp"

namespace dt::test {

// A host that has loaded the build tree's plugins (shared by all tests of one process).
inline const PluginHost& host() {
  static const std::unique_ptr<PluginHost> h = [] {
    auto p = std::make_unique<PluginHost>();
    p->load_from(PluginHost::default_search_path());
    return p;
  }();
  return *h;
}

class WarningCounter {
 public:
  WarningCounter() {
    previous_ = log::set_sink([this](log::Level level, const std::string& source, const std::string& message) {
      if (level >= log::Level::warning) {
        ++count_;
        last_ = source + ": " + message;
      }
    });
  }
  ~WarningCounter() { log::set_sink(previous_); }
  int count() const { return count_; }
  const std::string& last() const { return last_; }

 private:
  log::Sink previous_;
  int count_ = 0;
  std::string last_;
};

}  // namespace dt::test
