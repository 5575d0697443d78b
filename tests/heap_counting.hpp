// tspace tests: global operator new and delete replaced to count the heap, for the executables that measure it
// (tspace_allocation_tests: Workspace reuse allocates nothing, and the scratch bounds; tspace_bench: the scratch
// counters). It defines the replacement operators, so include it in one translation unit of such an
// executable only, and not in a sanitizer build (whose runtimes replace operator new themselves).
#pragma once

#include <atomic>
#include <cstdlib>
#include <malloc.h>
#include <new>

namespace test::heap {
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};
inline std::atomic<std::size_t> live_bytes{0}, peak_bytes{0};  // (glibc's usable sizes: what the blocks hold)

inline void* counted_allocation(std::size_t n) {
    if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
    void* p = std::malloc(n ? n : 1);
    if (p) {
        const std::size_t live = live_bytes += malloc_usable_size(p);
        std::size_t peak = peak_bytes.load();
        while (live > peak && !peak_bytes.compare_exchange_weak(peak, live)) {}
    }
    return p;
}
inline void counted_free(void* p) {
    if (p) live_bytes -= malloc_usable_size(p);
    std::free(p);
}

// The most heap bytes f held at once beyond what was live before it.
template <class F>
std::size_t peak_bytes_in(F&& f) {
    const std::size_t before = live_bytes.load();
    peak_bytes = before;
    f();
    return peak_bytes.load() - before;
}

// Heap allocations made by f (on any thread).
template <class F>
long allocations_in(F&& f) {
    allocations = 0;
    counting = true;
    f();
    counting = false;
    return allocations.load();
}
}  // namespace test::heap

// (Out of line: where GCC inlines a delete into its caller, it sees std::free on a pointer from new and warns,
// -Wmismatched-new-delete.)
__attribute__((noinline)) void* operator new(std::size_t n) {
    if (void* p = test::heap::counted_allocation(n)) return p;
    throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t n) {
    if (void* p = test::heap::counted_allocation(n)) return p;
    throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return test::heap::counted_allocation(n); }
__attribute__((noinline)) void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return test::heap::counted_allocation(n); }
__attribute__((noinline)) void operator delete(void* p) noexcept { test::heap::counted_free(p); }
__attribute__((noinline)) void operator delete[](void* p) noexcept { test::heap::counted_free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { test::heap::counted_free(p); }
__attribute__((noinline)) void operator delete[](void* p, std::size_t) noexcept { test::heap::counted_free(p); }
