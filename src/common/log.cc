#include "common/log.h"

#include <cstdio>

namespace gridrl::log {
namespace {
Level g_level = Level::kWarn;

void emit(Level at, const char* tag, const std::string& message) {
  if (at < g_level) return;
  std::fprintf(stderr, "%s%s\n", tag, message.c_str());
}
}  // namespace

void set_level(Level level) { g_level = level; }
Level level() { return g_level; }
void debug(const std::string& message) { emit(Level::kDebug, "debug: ", message); }
void info(const std::string& message) { emit(Level::kInfo, "", message); }
void warn(const std::string& message) { emit(Level::kWarn, "warning: ", message); }
void error(const std::string& message) { emit(Level::kError, "error: ", message); }

}  // namespace gridrl::log
