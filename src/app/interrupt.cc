#include "app/interrupt.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace gridrl::app {
namespace {

// Two buffers and an atomic index: a note is written into the one not in use, then published,
// so the handler (which may run at any instant) always reads a whole note.
constexpr size_t kNoteSize = 1024;
char notes[2][kNoteSize];
std::atomic<int> current{-1};

extern "C" void on_signal(int signal) {
  const int k = current.load();
  if (k >= 0) {
    const ssize_t ignored = ::write(STDERR_FILENO, notes[k], std::strlen(notes[k]));
    (void)ignored;  // nothing more can be done about a failed write here
  }
  ::_exit(128 + signal);
}

}  // namespace

void say_on_interrupt(const std::string& note) {
  const int next = current.load() == 0 ? 1 : 0;
  std::string line = note;
  if (line.size() > kNoteSize - 2) line.resize(kNoteSize - 2);
  std::memcpy(notes[next], line.c_str(), line.size());
  notes[next][line.size()] = '\n';
  notes[next][line.size() + 1] = '\0';
  const bool first = current.exchange(next) < 0;
  if (first) {
    // A SIGINT the parent ignores (a background job of a script) stays ignored.
    if (std::signal(SIGINT, on_signal) == SIG_IGN) std::signal(SIGINT, SIG_IGN);
    std::signal(SIGTERM, on_signal);
  }
}

}  // namespace gridrl::app
