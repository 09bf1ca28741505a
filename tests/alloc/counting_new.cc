// A counting global operator new for gridrl_alloc_tests (allocation_count.h). Every plain,
// array and nothrow form is replaced, so that no allocation made by a form left to the runtime
// is released by ours, or the other way round; the aligned forms stay the runtime's, news and
// deletes alike. It costs one relaxed atomic increment per allocation.
#include <atomic>
#include <cstdlib>
#include <new>

#include "allocation_count.h"

#if GRIDRL_COUNT_ALLOCATIONS

namespace {
std::atomic<std::uint64_t> g_allocations{0};

void* counted_malloc(std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* counted_malloc_or_throw(std::size_t size) {
  if (void* p = counted_malloc(size)) return p;
  throw std::bad_alloc();
}
}  // namespace

// GCC's -Wmismatched-new-delete flags free() inside a replacement operator delete; pairing
// malloc/free here is exactly what a replacement must do.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) { return counted_malloc_or_throw(size); }
void* operator new[](std::size_t size) { return counted_malloc_or_throw(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_malloc(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_malloc(size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace gridrl::alloc_test {
bool counting() { return true; }
std::uint64_t allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace gridrl::alloc_test

#else

namespace gridrl::alloc_test {
bool counting() { return false; }
std::uint64_t allocations() { return 0; }
}  // namespace gridrl::alloc_test

#endif
