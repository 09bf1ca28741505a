// Reading a JSON file, with the errors every command gives for it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace gridrl {

// The file's JSON value. Throws Error naming the file when it cannot be opened or is not valid
// JSON (with the parser's position).
nlohmann::json read_json_file(const std::string& path);
// The same for a file that must hold one JSON object ("expected a JSON object" otherwise).
nlohmann::json read_json_object_file(const std::string& path);

}  // namespace gridrl
