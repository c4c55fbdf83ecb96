// Counts every heap allocation in the test binary while armed: replacement
// operator new/delete (all forms) and malloc/calloc/realloc/aligned_alloc
// interposed over glibc's; under AddressSanitizer, which owns malloc, its
// allocator hook counts every malloc-family call instead (operator new too).
// Include in exactly one translation unit.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define SQHOI_COUNT_MALLOC 0
#define SQHOI_RAW_MALLOC(n) std::malloc(n)
#define SQHOI_RAW_MEMALIGN(a, n) std::aligned_alloc(a, ((n) + (a) - 1) / (a) * (a))
#define SQHOI_RAW_FREE(p) std::free(p)
#else
#define SQHOI_COUNT_MALLOC 1
#define SQHOI_RAW_MALLOC(n) __libc_malloc(n)
#define SQHOI_RAW_MEMALIGN(a, n) __libc_memalign(a, n)
#define SQHOI_RAW_FREE(p) __libc_free(p)
#endif

#include <cstddef>
#include <cstdlib>
#include <new>

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);
extern "C" void __libc_free(void*);

namespace sqhoi::testing {
inline bool g_heap_armed = false;
inline long g_heap_calls = 0;
inline void CountHeap() {
  if (g_heap_armed) ++g_heap_calls;
}
// Arms the counter for its lifetime; calls() is the count so far.
struct HeapCounter {
  HeapCounter() { g_heap_calls = 0; g_heap_armed = true; }
  ~HeapCounter() { g_heap_armed = false; }
  long calls() const { return g_heap_calls; }
};
}  // namespace sqhoi::testing

#if !SQHOI_COUNT_MALLOC
// From libasan (sanitizer/allocator_interface.h, which gcc does not ship).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace sqhoi::testing {
inline void CountAsanMalloc(const volatile void*, size_t) { CountHeap(); }
inline void IgnoreAsanFree(const volatile void*) {}
inline const int g_asan_hooks_installed = __sanitizer_install_malloc_and_free_hooks(CountAsanMalloc, IgnoreAsanFree);
}  // namespace sqhoi::testing
#endif

#if SQHOI_COUNT_MALLOC
extern "C" void* malloc(size_t n) { sqhoi::testing::CountHeap(); return __libc_malloc(n); }
extern "C" void* calloc(size_t a, size_t b) { sqhoi::testing::CountHeap(); return __libc_calloc(a, b); }
extern "C" void* realloc(void* p, size_t n) { sqhoi::testing::CountHeap(); return __libc_realloc(p, n); }
extern "C" void* aligned_alloc(size_t a, size_t n) { sqhoi::testing::CountHeap(); return __libc_memalign(a, n); }
extern "C" void free(void* p) { __libc_free(p); }
#endif

void* operator new(size_t n) {
  sqhoi::testing::CountHeap();
  if (void* p = SQHOI_RAW_MALLOC(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void* operator new(size_t n, std::align_val_t a) {
  sqhoi::testing::CountHeap();
  if (void* p = SQHOI_RAW_MEMALIGN(static_cast<size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(size_t n, const std::nothrow_t&) noexcept { sqhoi::testing::CountHeap(); return SQHOI_RAW_MALLOC(n ? n : 1); }
void* operator new[](size_t n, const std::nothrow_t&) noexcept { sqhoi::testing::CountHeap(); return SQHOI_RAW_MALLOC(n ? n : 1); }
void operator delete(void* p) noexcept { SQHOI_RAW_FREE(p); }
void operator delete[](void* p) noexcept { SQHOI_RAW_FREE(p); }
void operator delete(void* p, size_t) noexcept { SQHOI_RAW_FREE(p); }
void operator delete[](void* p, size_t) noexcept { SQHOI_RAW_FREE(p); }
void operator delete(void* p, std::align_val_t) noexcept { SQHOI_RAW_FREE(p); }
void operator delete[](void* p, std::align_val_t) noexcept { SQHOI_RAW_FREE(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { SQHOI_RAW_FREE(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { SQHOI_RAW_FREE(p); }
