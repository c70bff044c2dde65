// Allocation counting for the allocation tests (a glibc malloc interposer, or ASan's allocator hooks in the
// sanitizer build). Linked into every test binary.
#include "alloc_counter.hpp"

#include <cstddef>
#include <cstdlib>

namespace {
thread_local bool g_counting = false;
thread_local std::size_t g_count = 0;
inline void note() noexcept {
  if (g_counting) ++g_count;
}
}  // namespace

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LEGQP_TEST_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define LEGQP_TEST_ASAN 1
#endif

#ifdef LEGQP_TEST_ASAN
// Under AddressSanitizer, which owns malloc, the count comes from its allocator hooks instead of an interposer.
#include <sanitizer/allocator_interface.h>
namespace {
void on_malloc(const volatile void*, std::size_t) { note(); }
void on_free(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t n, std::size_t s);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t a, std::size_t n);
}

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  note();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
void* memalign(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  note();
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#endif

namespace legqp::test {
std::size_t allocations_in_window() noexcept { return g_count; }
AllocationWindow::AllocationWindow() noexcept {
  g_count = 0;
  g_counting = true;
}
AllocationWindow::~AllocationWindow() { g_counting = false; }
std::size_t AllocationWindow::count() const noexcept { return g_count; }
}  // namespace legqp::test
