// One logger: messages to stderr with a level; the CLI chooses how much to show.
#pragma once

#include <string>

namespace gridrl::log {

enum class Level { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3, kQuiet = 4 };

void set_level(Level level);
Level level();
void debug(const std::string& message);
void info(const std::string& message);
void warn(const std::string& message);
void error(const std::string& message);

}  // namespace gridrl::log
