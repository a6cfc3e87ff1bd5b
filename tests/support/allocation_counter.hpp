// Counting heap allocations in a test executable, plugins included.
//
// malloc and friends are interposed in the executable that includes this header, so every
// heap allocation of the process goes through here: operator new (libstdc++'s calls
// malloc), Eigen's aligned buffers (Eigen calls malloc directly, not operator new) and
// anything a dlopen-ed plugin allocates. Counting is off except inside an AllocationCount.
// Under AddressSanitizer the sanitizer's allocator hooks count instead (same allocations).
// Include this header in exactly ONE source file of a test executable.
#pragma once

#include <atomic>
#include <cstddef>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define COLEARN_ALLOCATION_COUNT_BY_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COLEARN_ALLOCATION_COUNT_BY_SANITIZER 1
#endif
#endif

#ifdef COLEARN_ALLOCATION_COUNT_BY_SANITIZER
// Under AddressSanitizer malloc belongs to the sanitizer's allocator and cannot be
// interposed again; it calls these hooks for every allocation instead (plugins included).
#include <sanitizer/allocator_interface.h>
namespace {
void count_allocation_hook(const volatile void*, std::size_t) { note_allocation(); }
void ignore_free_hook(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(count_allocation_hook, ignore_free_hook);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) noexcept {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  note_allocation();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}

#endif  // COLEARN_ALLOCATION_COUNT_BY_SANITIZER

namespace colearn::test {

/// Counts the heap allocations made while it lives.
class AllocationCount {
 public:
  AllocationCount() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCount() { g_counting = false; }
  long stop() {
    g_counting = false;
    return g_allocations.load();
  }
};

}  // namespace colearn::test
