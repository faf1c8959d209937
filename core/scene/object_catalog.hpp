// The object categories of the synthetic benchmark, each a family of primitive shapes with
// randomised dimensions: box, cylinder (bottle), sphere (apple), rod (flute/knife) and hammer are
// the seen categories; plate, shovel and spoon the novel ones (split S3).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "core/scene/object_model.hpp"

namespace dt {

const std::vector<std::string>& seen_categories();
const std::vector<std::string>& novel_categories();

// A random instance of the category; throws on an unknown category.
ObjectModel make_object(const std::string& category, const std::string& id, double density, std::mt19937_64& rng);

}  // namespace dt
