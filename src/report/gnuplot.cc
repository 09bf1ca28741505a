#include "report/gnuplot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"

namespace gridrl::report {
namespace {

// Quotes for /bin/sh: everything inside single quotes is literal.
std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string run_capture(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  pclose(pipe);
  return out;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool non_empty_file(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) > 0;
}

}  // namespace

bool find_program(const std::string& program, std::string* path) {
  if (program.find('/') != std::string::npos) {
    *path = program;
    return access(program.c_str(), X_OK) == 0;
  }
  const char* env = std::getenv("PATH");
  std::istringstream dirs(env != nullptr ? env : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) {
      *path = candidate;
      return true;
    }
  }
  return false;
}

std::string gp_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
  }
  return out + "\"";
}

Gnuplot::Gnuplot(GnuplotOptions options) : options_(std::move(options)) {
  if (!find_program(options_.program, &program_)) {
    throw Error("gnuplot not found: apt-get install gnuplot-nox (looked for '" + options_.program +
                "'" + (options_.program.find('/') == std::string::npos ? " on PATH)" : ")"));
  }
  // pngcairo draws anti-aliased lines and UTF-8 text; plain png (libgd) is the fallback.
  const std::string terminals = run_capture(shell_quote(program_) + " -e 'set terminal' 2>&1");
  png_terminal_ = terminals.find("pngcairo") != std::string::npos ? "pngcairo" : "png";
  if (!terminals.empty() && terminals.find("svg") == std::string::npos) {
    throw Error("gnuplot at " + program_ + " has no svg terminal");
  }
}

std::string Gnuplot::header(const std::string& name, const std::string& size) const {
  std::ostringstream s;
  s << "# gridrl report: " << name << ". Restyle and redraw with: gnuplot " << name << ".gp\n"
    << "# (run in this directory; the plot is drawn to PNG, then replotted to SVG)\n"
    << "set terminal " << png_terminal_ << " size " << size
    << " noenhanced font 'Sans,11' background rgb 'white'\n"
    << "set output '" << name << ".png'\n"
    << "set encoding utf8\n";
  return s.str();
}

Figure Gnuplot::render(const std::string& dir, const std::string& name,
                       const std::string& body) const {
  return render(dir, name, body, options_.width, options_.height);
}

Figure Gnuplot::render(const std::string& dir, const std::string& name, const std::string& body,
                       int width, int height) const {
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  Figure f{dir + "/" + name + ".gp", dir + "/" + name + ".png", dir + "/" + name + ".svg"};
  std::string script = header(name, size) + body;
  if (!script.empty() && script.back() != '\n') script += '\n';
  script +=
      "set output\n"  // closes the PNG before the SVG is drawn
      "set terminal svg size " +
      size +
      " dynamic noenhanced font 'Sans,11' background rgb 'white'\n"
      "set output '" +
      name + ".svg'\nreplot\nset output\n";
  write_file_atomic(f.script, script);
  std::error_code ec;
  std::filesystem::remove(f.png, ec);
  std::filesystem::remove(f.svg, ec);
  const std::string log_path = dir + "/" + name + ".log";
  const std::string command = "cd " + shell_quote(dir) + " && " + shell_quote(program_) + " " +
                              shell_quote(name + ".gp") + " > " + shell_quote(name + ".log") +
                              " 2>&1";
  const int status = std::system(command.c_str());
  const std::string messages = read_text(log_path);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error(f.script + ": gnuplot failed (exit status " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status) + "):\n" +
                messages);
  }
  if (!non_empty_file(f.png) || !non_empty_file(f.svg)) {
    throw Error(f.script + ": gnuplot ran but did not write " + name + ".png and " + name +
                ".svg:\n" + messages);
  }
  if (messages.empty()) {
    std::filesystem::remove(log_path, ec);  // no news: keep the directory tidy
  } else {
    log::warn(f.script + ": gnuplot said: " + messages);
  }
  return f;
}

}  // namespace gridrl::report
