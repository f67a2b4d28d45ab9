#pragma once
// Heap allocation counter for the allocation-free tests (tests/test_newton_euler.cpp,
// tests/test_topp.cpp). Include it in exactly one source file of a test binary: it defines
// malloc and friends.
#include <atomic>
#include <cstddef>

// ---- allocation counter -------------------------------------------------------------------
// glibc's malloc family is interposed so that every heap allocation (operator new and Eigen's
// aligned_malloc both end in malloc) is counted, but only while g_count_allocations is set.
// AddressSanitizer owns malloc itself (interposing it crashes during test discovery), so under
// ASan the counter is compiled out and the allocation test reports a skip.
#if defined(__SANITIZE_ADDRESS__)
#define COPLAN_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COPLAN_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef COPLAN_COUNT_ALLOCATIONS
#define COPLAN_COUNT_ALLOCATIONS 1
#endif
#if COPLAN_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
inline void noteAllocation() {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace
extern "C" {
void* malloc(std::size_t n) {
  noteAllocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  noteAllocation();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  noteAllocation();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  noteAllocation();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  noteAllocation();
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  noteAllocation();
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;  // ENOMEM
}
}
#else
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace
#endif
