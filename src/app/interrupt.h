// Ctrl-C (SIGINT) or SIGTERM during a long command: the process says on stderr what it leaves
// and how to go on, then exits at once with 128 + the signal. What it has written is whole
// (every result and checkpoint is written atomically), so nothing is lost but the work in
// progress.
#pragma once

#include <string>

namespace gridrl::app {

// Installs the handler (once) and sets what it says; a later call replaces the note.
void say_on_interrupt(const std::string& note);

}  // namespace gridrl::app
