// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An allocator for kerf's large scratch arrays. Blocks of at least kMapMinBytes are mappings of
// their own on transparent huge pages, unmapped when freed (map_block, below); the others come
// from operator new, as with std::allocator, and those of at least kHugeAdviceBytes among them
// (where blocks are not mapped, and the first block of each size class) get huge-page advice
// over the whole 2 MiB pages inside. Filling a large block so takes a page fault per 2 MiB
// instead of one per 4 KiB, and nothing is held after the call unless a kerf::ScratchMemory asks
// for it. Private to src/. docs/memory.md gives the measurements.

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

#if defined(__linux__) && !defined(KERF_NO_LARGE_PAGES)
#define KERF_LARGE_PAGES 1
#include <sys/mman.h>
#endif

#if defined(__SANITIZE_ADDRESS__)
#define KERF_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define KERF_ASAN 1
#endif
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

/// While a kerf::ScratchMemory lives on a thread (include/kerf/memory.h: the caller asks for it),
/// freed blocks of at least kCacheMinBytes are kept on that thread, up to kCacheMaxBytes, and
/// handed out again for the next block of the same size class or a slightly larger one (four
/// classes per power of two; a block is its class's size): a planar map built again finds memory
/// that is already backed instead of faulting fresh pages in (~20 µs each on this project's VMs;
/// docs/memory.md). The first block of each class a thread frees goes back to operator delete
/// instead: an allocator that adapts to the sizes it sees freed (glibc raises its mmap threshold
/// to them) keeps adapting as it would without the cache. When the last ScratchMemory on the
/// thread ends, the kept blocks are freed; without one, nothing is kept.
inline constexpr std::size_t kCacheMinBytes = std::size_t{256} << 10;
inline constexpr std::size_t kCacheMaxBytes = std::size_t{256} << 20;

class BlockCache {
 public:
  static constexpr int kClasses = 4 * 40;  // up to 2^58 bytes
  static std::size_t class_bytes(int c) {
    const std::size_t base = kCacheMinBytes << (c / 4);
    return base + base / 4 * static_cast<std::size_t>(c % 4);
  }
  /// The smallest class whose blocks hold n bytes, for kCacheMinBytes <= n <= class_bytes(kClasses - 1)
  /// (cached_class below keeps to that).
  static int size_class(std::size_t n) {
    int c = 4 * std::max(0, static_cast<int>(std::bit_width((n - 1) / kCacheMinBytes)) - 1);
    while (class_bytes(c) < n) ++c;
    return c;
  }
  /// A kept block of class c, or of one of the next kTakeUp classes (less than twice as
  /// large: a block freed by one stage serves the next stage's slightly smaller arrays); its
  /// class in `got`; nullptr when there is none.
  static constexpr int kTakeUp = 3;
  void* take(int c, int& got) {
    for (int k = c; k <= std::min(c + kTakeUp, kClasses - 1); ++k) {
      if (free_[k].empty()) continue;
      void* p = free_[k].back();
      free_[k].pop_back();
      kept_ -= class_bytes(k);
      got = k;
      return p;
    }
    return nullptr;
  }
  /// Keeps a freed block of class c; false when the caller must free it.
  bool keep(void* p, int c) {
    if (scopes_ == 0) return false;
    if (!seen_[c]) return seen_[c] = true, false;
    const std::size_t bytes = class_bytes(c);
    if (kept_ + bytes > kCacheMaxBytes) return false;
    free_[c].push_back(p);
    static_cast<std::uint64_t*>(p)[1] = uses_;  // when it was kept, in the block's header
    kept_ += bytes;
    return true;
  }
  /// Counts a large allocation; every 64, frees the blocks kept for more than kMaxAge of them:
  /// what earlier work kept and the work now does not reuse goes back.
  static constexpr std::uint64_t kMaxAge = 256;
  void used() {
    if ((++uses_ & 63) == 0 && kept_ > 0) forget_old();
  }
  void forget_old();
  std::size_t kept() const { return kept_; }
  /// ScratchMemory objects alive on the thread: blocks are kept only while there is one.
  void enter() { ++scopes_; }
  void leave() {
    if (scopes_ > 0 && --scopes_ == 0) release();
  }
  void release();
  ~BlockCache() {
    release();
    gone() = true;
  }
  /// The calling thread's cache; nullptr while the thread is ending (after its cache).
  static BlockCache* get() {
    if (gone()) return nullptr;
    thread_local BlockCache cache;
    return gone() ? nullptr : &cache;
  }

 private:
  static bool& gone() {
    thread_local bool g = false;  // trivially destructible: readable after the cache is gone
    return g;
  }
  std::vector<void*> free_[kClasses];
  bool seen_[kClasses] = {};
  std::size_t kept_ = 0;
  std::uint64_t uses_ = 0;
  int scopes_ = 0;
};

/// Blocks of at least kMapMinBytes (with their header) are mappings of their own, a whole
/// number of 2 MiB pages long, 2 MiB aligned and advised MADV_HUGEPAGE throughout, unmapped
/// when freed: filling one costs a page fault per 2 MiB (~0.07 ms per MiB on this project's VMs
/// against ~4 ms with 4 KiB pages, docs/memory.md) and nothing is held after the call. Only
/// where transparent huge pages are enabled (`always` or `madvise`), and not under
/// AddressSanitizer, whose own operator new checks bounds.
inline constexpr std::size_t kMapMinBytes = std::size_t{1} << 20;

inline std::size_t mapped_length(std::size_t bytes) { return (bytes + kHugePage - 1) & ~(kHugePage - 1); }

/// Whether the kernel's transparent huge pages are `always` or `madvise` (read once; src/memory.cpp).
bool huge_pages_enabled();

inline bool map_blocks() {
#if defined(KERF_LARGE_PAGES) && !defined(KERF_ASAN)
  static const bool on = huge_pages_enabled();
  return on;
#else
  return false;
#endif
}

/// True the first time a block of class c is allocated in the process. That block comes from
/// operator new (and goes back to operator delete), as every block did before blocks were
/// mapped: an allocator that adapts to the sizes it sees freed (glibc raises its mmap and trim
/// thresholds to them, so that the caller's own medium-sized arrays are served from a heap that
/// stays backed) keeps seeing each size once.
inline bool first_of_class(int c) noexcept {
  static std::atomic<bool> seen[BlockCache::kClasses] = {};
  return !seen[c].exchange(true, std::memory_order_relaxed);
}

/// A huge-page mapping of mapped_length(bytes), or nullptr when the kernel refuses one.
inline void* map_block([[maybe_unused]] std::size_t bytes) noexcept {
#ifdef KERF_LARGE_PAGES
  const std::size_t len = mapped_length(bytes);
  if (len < bytes || len > static_cast<std::size_t>(-1) - kHugePage) return nullptr;
  void* base = mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
  const auto b = reinterpret_cast<std::uintptr_t>(base);
  const std::uintptr_t a = (b + kHugePage - 1) & ~(kHugePage - 1);
  // The over-long mapping's unaligned head, if any, and its tail (b + kHugePage > a always).
  if (a > b) munmap(base, a - b);
  munmap(reinterpret_cast<void*>(a + len), b + kHugePage - a);
  madvise(reinterpret_cast<void*>(a), len, MADV_HUGEPAGE);  // advice: harmless where refused
  return reinterpret_cast<void*>(a);
#else
  return nullptr;
#endif
}

inline void unmap_block([[maybe_unused]] void* p, [[maybe_unused]] std::size_t bytes) noexcept {
#ifdef KERF_LARGE_PAGES
  munmap(p, mapped_length(bytes));
#endif
}

inline void large_free(void* p, [[maybe_unused]] std::size_t n) noexcept {
#ifdef __cpp_sized_deallocation
  ::operator delete(p, n);
#else
  ::operator delete(p);  // clang before 19 leaves sized deallocation off by default
#endif
}

/// Blocks of a size class carry their class in a header of kBlockHeader bytes before the
/// memory handed out (a kept block may serve a smaller request of a lower class): the class
/// (int, offset 0), whether the block is a mapping of its own (int, offset 4) and, while kept,
/// when it was kept (uint64, offset 8).
inline constexpr std::size_t kBlockHeader = 64;

/// Frees a block of class c (its header's address) the way it was allocated.
inline void free_block(void* p, int c) noexcept {
  if (static_cast<const int*>(p)[1] != 0) unmap_block(p, BlockCache::class_bytes(c));
  else large_free(p, BlockCache::class_bytes(c));
}

inline void BlockCache::forget_old() {
  for (int c = 0; c < kClasses; ++c) {
    auto& v = free_[c];
    std::size_t out = 0;
    for (void* p : v) {
      if (uses_ - static_cast<const std::uint64_t*>(p)[1] > kMaxAge) {
        free_block(p, c);
        kept_ -= class_bytes(c);
      } else {
        v[out++] = p;
      }
    }
    v.resize(out);
  }
}

inline void BlockCache::release() {
  for (int c = 0; c < kClasses; ++c) {
    if (free_[c].empty()) continue;
    for (void* p : free_[c]) free_block(p, c);
    free_[c].clear();
    free_[c].shrink_to_fit();
  }
  kept_ = 0;
}

/// The size class of an n-byte request with its header, or -1 for requests served as they are
/// (below kCacheMinBytes, or beyond the largest class, where n + header could also overflow).
inline int cached_class(std::size_t n) {
  if (n < kCacheMinBytes || n > BlockCache::class_bytes(BlockCache::kClasses - 1) - kBlockHeader) return -1;
  return BlockCache::size_class(n + kBlockHeader);
}

/// Allocates n bytes: a kept block (above), a mapping of its own (map_block) or operator new,
/// advised MADV_HUGEPAGE over the whole huge pages inside from kHugeAdviceBytes on (Linux).
/// Throws std::bad_alloc on failure.
inline void* large_allocate(std::size_t n) {
  const int c = cached_class(n);
  if (c < 0) return ::operator new(n);
  int got = c;
  void* p = nullptr;
  BlockCache* cache = BlockCache::get();
  if (cache) {
    cache->used();
    if (cache->kept() > 0) p = cache->take(c, got);
  }
  if (!p) {
    const std::size_t bytes = BlockCache::class_bytes(c);
    if (bytes >= kMapMinBytes && map_blocks() && !first_of_class(c) && (p = map_block(bytes))) {
      static_cast<int*>(p)[1] = 1;
    } else {
      p = ::operator new(bytes);
      static_cast<int*>(p)[1] = 0;
#ifdef KERF_LARGE_PAGES
      if (bytes >= kHugeAdviceBytes) {
        const auto [s, e] = huge_pages_inside(p, bytes);
        // Advice: where huge pages are unavailable or disabled it fails or does nothing, harmlessly.
        if (e > s) madvise(reinterpret_cast<void*>(s), e - s, MADV_HUGEPAGE);
      }
#endif
    }
  }
  *static_cast<int*>(p) = got;
  return static_cast<unsigned char*>(p) + kBlockHeader;
}

/// Frees (or keeps) a block from large_allocate(n) with the same n.
inline void large_deallocate(void* q, std::size_t n) noexcept {
  if (cached_class(n) < 0) return large_free(q, n);
  void* p = static_cast<unsigned char*>(q) - kBlockHeader;
  const int c = *static_cast<const int*>(p);
  try {
    if (BlockCache* cache = BlockCache::get(); cache && cache->keep(p, c)) return;
  } catch (...) {  // no room to note the block: free it
  }
  free_block(p, c);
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
