// The allocations made so far in this process, counted by the replacement operator new of
// counting_new.cc: only gridrl_alloc_tests links it, so neither gridrl nor the other tests pay
// for it or run without their runtime's allocator.
#pragma once

#include <cstdint>

namespace gridrl::alloc_test {

// False in a sanitizer build: AddressSanitizer replaces operator new itself, and a second
// replacement would take every allocation away from its checks; the count then stays 0.
bool counting();
// Every operator new (plain, array, nothrow; on any thread) since the process started.
std::uint64_t allocations();

}  // namespace gridrl::alloc_test
