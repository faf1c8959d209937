#include "core/adapters/generator.hpp"

#include <algorithm>
#include <cstring>

#include "core/adapters/host_callbacks.hpp"
#include "core/adapters/plugin_vtable.hpp"
#include "core/common/error.hpp"

namespace dt {

Generator::Generator(std::shared_ptr<const Plugin> plugin, std::size_t dim, std::size_t condition_dim, uint64_t seed,
                     const std::map<std::string, std::string>& options)
    : plugin_(std::move(plugin)), dim_(dim), condition_dim_(condition_dim) {
  vt_ = plugin_vtable<dt_generator_vtable>(plugin_.get(), DT_KIND_GENERATOR);
  std::vector<dt_option> opts;
  for (const auto& [k, v] : options) opts.push_back({k.c_str(), v.c_str()});
  dt_generator_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_GENERATOR_SPEC_VERSION;
  spec.dim = static_cast<uint32_t>(dim);
  spec.condition_dim = static_cast<uint32_t>(condition_dim);
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(opts.size());
  spec.options = opts.data();
  check(vt_.create(&spec, &handle_), "create");
}

Generator::~Generator() {
  if (handle_) vt_.destroy(handle_);
}

double Generator::train(const std::vector<double>& examples, const std::vector<double>& conditions, std::size_t steps) {
  const std::size_t count = examples.size() / dim_;
  if (count == 0 || examples.size() != count * dim_) throw Error("generator train: examples are not count x dim");
  if (!conditions.empty() && conditions.size() != count * condition_dim_)
    throw Error("generator train: conditions are not count x condition_dim");
  double loss = 0;
  check(vt_.train(handle_, examples.data(), conditions.empty() ? nullptr : conditions.data(), static_cast<uint32_t>(count),
                  static_cast<uint32_t>(steps), &loss),
        "train");
  return loss;
}

std::vector<double> Generator::sample(const std::vector<double>& conditions, std::size_t count) {
  if (!conditions.empty() && conditions.size() != count * condition_dim_)
    throw Error("generator sample: conditions are not count x condition_dim");
  std::vector<double> out(count * dim_);
  check(vt_.sample(handle_, conditions.empty() ? nullptr : conditions.data(), static_cast<uint32_t>(count), out.data()),
        "sample");
  return out;
}

std::string Generator::save() const {
  std::string bytes;
  check(vt_.save(handle_, string_writer(*plugin_), &bytes), "save");
  return bytes;
}

void Generator::load(const std::string& bytes) { check(vt_.load(handle_, bytes.data(), bytes.size()), "load"); }

}  // namespace dt
