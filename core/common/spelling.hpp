// Suggestions for mistyped names (config keys, subcommands).
#pragma once

#include <string>
#include <vector>

namespace dt {

// The known name nearest to `word` by edit distance, if it is close enough to be a typo of it (at
// most a third of the word's letters, rounded up, differ); "" otherwise.
std::string closest_name(const std::string& word, const std::vector<std::string>& known);

}  // namespace dt
