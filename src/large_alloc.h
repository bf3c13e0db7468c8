// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An allocator for kerf's large scratch arrays: operator new, as std::allocator, plus advice
// that the whole 2 MiB pages inside a block of at least kHugeAdviceBytes be backed by
// transparent huge pages, so that filling one takes a page fault per 2 MiB instead of one per
// 4 KiB. The blocks stay glibc's (or whatever operator new uses), so its heap keeps adapting
// to them as it would to std::vector's. Private to src/. docs/memory.md gives the measurements.

#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

#if defined(__linux__) && !defined(KERF_NO_LARGE_PAGES)
#define KERF_LARGE_PAGES 1
#include <sys/mman.h>
#endif

namespace kerf::detail {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
inline constexpr std::size_t kHugeAdviceBytes = 2 * kHugePage;  // at least one whole huge page inside

/// The whole 2 MiB pages inside [p, p + n), as [begin, end) (empty when there are none).
inline std::pair<std::uintptr_t, std::uintptr_t> huge_pages_inside(const void* p, std::size_t n) {
  const auto b = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t s = (b + kHugePage - 1) & ~(kHugePage - 1), e = (b + n) & ~(kHugePage - 1);
  return e > s ? std::pair{s, e} : std::pair{s, s};
}

/// Allocates n bytes with operator new; for n >= kHugeAdviceBytes (Linux) advises
/// MADV_HUGEPAGE over the whole huge pages inside the block. Throws std::bad_alloc on failure.
inline void* large_allocate(std::size_t n) {
  void* p = ::operator new(n);
#ifdef KERF_LARGE_PAGES
  if (n >= kHugeAdviceBytes) {
    const auto [s, e] = huge_pages_inside(p, n);
    // Advice: where huge pages are unavailable or disabled it fails or does nothing, harmlessly.
    if (e > s) madvise(reinterpret_cast<void*>(s), e - s, MADV_HUGEPAGE);
  }
#endif
  return p;
}

/// Frees a block from large_allocate(n) with the same n.
inline void large_deallocate(void* p, [[maybe_unused]] std::size_t n) noexcept {
#ifdef __cpp_sized_deallocation
  ::operator delete(p, n);
#else
  ::operator delete(p);  // clang before 19 leaves sized deallocation off by default
#endif
}

/// Stateless std allocator over large_allocate.
template <class T>
struct LargeAllocator {
  using value_type = T;
  LargeAllocator() = default;
  template <class U>
  constexpr LargeAllocator(const LargeAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(large_allocate(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { large_deallocate(p, n * sizeof(T)); }
  template <class U>
  friend constexpr bool operator==(const LargeAllocator&, const LargeAllocator<U>&) noexcept {
    return true;
  }
};

/// A std::vector for scratch arrays that may grow large.
template <class T>
using LargeVector = std::vector<T, LargeAllocator<T>>;

}  // namespace kerf::detail
