// Results and checkpoints are written atomically: a temporary file in the same directory,
// flushed to disk, then renamed over the target, so a killed run never leaves half a file.
#pragma once

#include <string>

namespace gridrl {

// Throws Error naming the path when the directory is missing or the write fails.
void write_file_atomic(const std::string& path, const std::string& content);

// The same for output too large to hold in memory: written piece by piece to the temporary
// file, renamed over `path` by commit(). Destroyed uncommitted (an error, an exception), it
// removes the temporary file and leaves `path` as it was.
//
//   AtomicFileWriter out(path);   // throws Error when the file cannot be created
//   out.write("a,b\n"); ...
//   out.commit();
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void write(const std::string& text);  // buffered; throws Error on a failed write
  void commit();                        // flush, fsync, rename; throws Error on failure

 private:
  void flush();
  void fail(const std::string& why);
  std::string path_, tmp_;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace gridrl
