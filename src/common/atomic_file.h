// Results and checkpoints are written atomically: a temporary file in the same directory,
// flushed to disk, then renamed over the target, so a killed run never leaves half a file.
#pragma once

#include <string>

namespace gridrl {

// Throws Error naming the path when the directory is missing or the write fails.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace gridrl
