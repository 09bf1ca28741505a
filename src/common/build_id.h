// The identity of the code that is running: the GNU build ID (a hash the linker writes over
// the linked output, `readelf -n`) of the executable or shared library holding gridrl's code.
// A disk cache keyed by it can never serve an answer an earlier build computed.
#pragma once

#include <string>

namespace gridrl {

// Hex digits of the build ID; empty when the object has none (linked with --build-id=none),
// in which case callers must not cache.
std::string code_build_id();

}  // namespace gridrl
