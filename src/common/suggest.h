// "Did you mean ...?" for names the user mistyped (subcommands, options, settings, OpenDSS
// properties).
#pragma once

#include <string>
#include <vector>

namespace gridrl {

// The name among `candidates` closest to `word` (edit distance, at most about a third of its
// length), or "" when none is close.
std::string closest_name(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace gridrl
