// The C++ adapter over a generator plugin's vtable (dt_generator.h).
#pragma once

#include <dextrack/dt_generator.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/adapters/plugin_instance.hpp"

namespace dt {

class Generator {
 public:
  Generator(std::shared_ptr<const Plugin> plugin, std::size_t dim, std::size_t condition_dim, uint64_t seed,
            const std::map<std::string, std::string>& options);

  std::size_t dim() const { return dim_; }
  std::size_t condition_dim() const { return condition_dim_; }
  // conditions empty: unconditional. Returns the plugin's training loss.
  double train(const std::vector<double>& examples, const std::vector<double>& conditions, std::size_t steps);
  std::vector<double> sample(const std::vector<double>& conditions, std::size_t count);  // count x dim
  std::string save() const { return instance_.save(); }
  void load(const std::string& bytes) { instance_.load(bytes); }

 private:
  PluginInstance<dt_generator_vtable, dt_generator> instance_;
  std::size_t dim_, condition_dim_;
};

}  // namespace dt
