// Small string helpers shared by the readers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace gridrl {

std::string to_lower(std::string_view text);
std::string trim(std::string_view text);
bool iequals(std::string_view a, std::string_view b);
bool istarts_with(std::string_view text, std::string_view prefix);
// Splits on any of `delims`, dropping empty pieces.
std::vector<std::string> split(std::string_view text, std::string_view delims);
// Parses a whole string as a double; false when it is not exactly one finite number.
bool parse_double_strict(std::string_view text, double* value);
// A number as `std::ostream <<` writes it (6 significant digits: "0.5", "1e-04").
std::string number_text(double x);

}  // namespace gridrl
