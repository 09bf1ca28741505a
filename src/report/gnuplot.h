// A small gnuplot driver. Each figure is a .gp script written next to its data files in the
// figures directory; gnuplot runs it there and draws the same plot to NAME.png and NAME.svg.
// The scripts and data stay, so a user can restyle a figure and rerun `gnuplot NAME.gp`.
#pragma once

#include <string>

namespace gridrl::report {

struct GnuplotOptions {
  std::string program = "gnuplot";  // a name looked up on PATH, or a path
  int width = 1000, height = 650;   // pixels (PNG) and SVG size
};

struct Figure {
  std::string script, png, svg;  // paths of the .gp and the two images
};

class Gnuplot {
 public:
  // Finds the program and the PNG terminal it offers (pngcairo, else png). Throws Error
  // "gnuplot not found: apt-get install gnuplot-nox" when the program is missing.
  explicit Gnuplot(GnuplotOptions options = {});

  // Writes DIR/NAME.gp (terminal settings, then `body`, which must end in a plot command),
  // runs it in DIR and checks that non-empty NAME.png and NAME.svg appeared. Throws Error with
  // gnuplot's messages when it fails.
  Figure render(const std::string& dir, const std::string& name, const std::string& body) const;
  // The same at `width` x `height` pixels instead of the options' size (a figure with many
  // controllers is drawn wider).
  Figure render(const std::string& dir, const std::string& name, const std::string& body, int width,
                int height) const;

  int width() const { return options_.width; }
  int height() const { return options_.height; }

  const std::string& png_terminal() const { return png_terminal_; }

 private:
  std::string header(const std::string& name, const std::string& size) const;

  GnuplotOptions options_;
  std::string program_;       // resolved path
  std::string png_terminal_;  // "pngcairo" or "png"
};

// A gnuplot double-quoted string literal for `text` ("\n" in text becomes a line break).
std::string gp_string(const std::string& text);

// True when `program` (a name on PATH or a path) exists and is executable.
bool find_program(const std::string& program, std::string* path);

}  // namespace gridrl::report
