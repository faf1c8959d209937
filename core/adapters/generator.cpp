#include "core/adapters/generator.hpp"

namespace dt {

Generator::Generator(std::shared_ptr<const Plugin> plugin, std::size_t dim, std::size_t condition_dim, uint64_t seed,
                     const std::map<std::string, std::string>& options)
    : instance_(std::move(plugin), DT_KIND_GENERATOR), dim_(dim), condition_dim_(condition_dim) {
  const std::vector<dt_option> list = option_pairs(options);
  dt_generator_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_GENERATOR_SPEC_VERSION;
  spec.dim = static_cast<uint32_t>(dim);
  spec.condition_dim = static_cast<uint32_t>(condition_dim);
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(list.size());
  spec.options = list.data();
  instance_.create(spec);
}

double Generator::train(const std::vector<double>& examples, const std::vector<double>& conditions, std::size_t steps) {
  const std::size_t count = examples.size() / dim_;
  if (count == 0 || examples.size() != count * dim_) throw Error("generator train: examples are not count x dim");
  if (!conditions.empty() && conditions.size() != count * condition_dim_)
    throw Error("generator train: conditions are not count x condition_dim");
  double loss = 0;
  instance_.call("train", &dt_generator_vtable::train, examples.data(), conditions.empty() ? nullptr : conditions.data(),
                 static_cast<uint32_t>(count), static_cast<uint32_t>(steps), &loss);
  return loss;
}

std::vector<double> Generator::sample(const std::vector<double>& conditions, std::size_t count) {
  if (!conditions.empty() && conditions.size() != count * condition_dim_)
    throw Error("generator sample: conditions are not count x condition_dim");
  std::vector<double> out(count * dim_);
  instance_.call("sample", &dt_generator_vtable::sample, conditions.empty() ? nullptr : conditions.data(),
                 static_cast<uint32_t>(count), out.data());
  return out;
}

}  // namespace dt
