#include "common/json_file.h"

#include <fstream>
#include <sstream>

#include "common/error.h"

namespace gridrl {

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
}

nlohmann::json read_json_object_file(const std::string& path) {
  nlohmann::json j = read_json_file(path);
  if (!j.is_object()) throw Error(path + ": expected a JSON object");
  return j;
}

}  // namespace gridrl
