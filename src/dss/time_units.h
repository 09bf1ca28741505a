// OpenDSS's times with a unit suffix (StepSize, avgwindowlen, ...): a number, then an optional
// h, m or s (seconds when omitted), as its interpretTimeStepSize and IntervalUnits read them.
#pragma once

#include <string>
#include <string_view>

namespace gridrl::dss {

// Splits `text` (trimmed) into the number before the unit and the unit's seconds (3600, 60 or
// 1). False when it ends in another letter; the caller names the property in its error.
bool split_time_unit(std::string_view text, std::string* number, double* seconds_per_unit);

}  // namespace gridrl::dss
