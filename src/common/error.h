// Errors that carry where they came from: "file:line: message".
#pragma once

#include <stdexcept>
#include <string>

namespace gridrl {

// A place in an input file; line 0 means "the whole file" or "not from a file".
struct SourceLocation {
  std::string file;
  int line = 0;

  std::string str() const {
    if (file.empty()) return "";
    return line > 0 ? file + ":" + std::to_string(line) : file;
  }
};

// The one exception type gridrl throws for bad input and failed computations.
// what() is the complete user-facing message, location first when known.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  Error(const SourceLocation& where, const std::string& message)
      : std::runtime_error(where.str().empty() ? message : where.str() + ": " + message) {}
};

}  // namespace gridrl
