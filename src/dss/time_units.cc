#include "dss/time_units.h"

#include <cctype>

#include "common/strings.h"

namespace gridrl::dss {

bool split_time_unit(std::string_view text, std::string* number, double* seconds_per_unit) {
  std::string v = trim(text);
  *seconds_per_unit = 1;
  if (!v.empty() && std::isalpha(static_cast<unsigned char>(v.back()))) {
    const char unit = static_cast<char>(std::tolower(static_cast<unsigned char>(v.back())));
    if (unit == 'h') {
      *seconds_per_unit = 3600;
    } else if (unit == 'm') {
      *seconds_per_unit = 60;
    } else if (unit != 's') {
      return false;
    }
    v.pop_back();
  }
  *number = trim(v);
  return true;
}

}  // namespace gridrl::dss
