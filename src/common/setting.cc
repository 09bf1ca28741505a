#include "common/setting.h"

#include <cmath>
#include <sstream>

#include "common/strings.h"

namespace gridrl {

std::string range_error(const Setting& s, double value, bool whole) {
  const bool above_low = s.low_open ? value > s.low : value >= s.low;
  const bool below_high = s.high_open ? value < s.high : value <= s.high;
  // An unbounded end still excludes infinity and NaN: every setting is a finite number.
  if (above_low && below_high && std::isfinite(value) && (!whole || value == std::floor(value))) {
    return "";
  }
  std::ostringstream why;
  why << (whole           ? "must be a whole number"
          : s.finite_only ? "must be a finite number"
                          : "must be a number");
  const char* lo = s.low_open ? " < " : " <= ";
  const char* hi = s.high_open ? " < " : " <= ";
  if (std::isfinite(s.low) && std::isfinite(s.high)) {
    why << " with " << s.low << lo << "x" << hi << s.high;
  } else if (std::isfinite(s.low)) {
    why << (s.low_open ? " > " : " >= ") << s.low;
  } else if (std::isfinite(s.high)) {
    why << (s.high_open ? " < " : " <= ") << s.high;
  }
  if (*s.meaning != '\0') why << " (" << s.meaning << ")";
  return why.str();
}

std::string field_range_error(const Setting& s, double value, bool whole) {
  const std::string e = range_error(s, value, whole);
  if (e.empty()) return e;
  return std::string(s.key) + (s.flag ? std::string(" (") + s.flag + ")" : "") + " " + e +
         ", not " + number_text(value);
}

}  // namespace gridrl
