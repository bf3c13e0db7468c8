// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An allocator for kerf's large scratch arrays: blocks of at least kLargeBlock bytes are mapped
// on their own (from 2 MiB on aligned to 2 MiB and advised for transparent huge pages, so that
// filling one takes a page fault per 2 MiB instead of one per 4 KiB) and kept in a bounded cache
// when freed, so the next stage or build reuses them without faulting. Everything smaller goes
// to operator new. Private to src/. docs/memory.md gives the measurements behind it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <new>
#include <vector>

#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__) && !defined(KERF_NO_LARGE_PAGES)
#define KERF_LARGE_PAGES 1
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#undef KERF_LARGE_PAGES  // the sanitizers must see every block (bounds, poisoning)
#endif
#endif
#ifdef KERF_LARGE_PAGES
#include <sys/mman.h>
#endif

namespace kerf::detail {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
inline constexpr std::size_t kLargeBlock = std::size_t{128} << 10;  // glibc's initial mmap threshold
inline constexpr std::size_t kMaxCachedBlocks = 64;
inline constexpr std::size_t kMaxCachedBytes = std::size_t{512} << 20;
inline constexpr std::size_t kMaxCachedSmallBytes = std::size_t{32} << 20;  // of blocks < 2 MiB

/// Mapping length for a large block of n bytes: a power of two (at least kLargeBlock), so that
/// blocks freed by one stage fit the next stage's requests of about the same size.
inline std::size_t large_block_length(std::size_t n) {
  std::size_t len = kLargeBlock;
  while (len < n) len *= 2;
  return len;
}

#ifdef KERF_LARGE_PAGES
/// Freed large blocks kept for reuse, at most kMaxCachedBlocks and kMaxCachedBytes (of which
/// kMaxCachedSmallBytes in blocks below 2 MiB); blocks of huge pages are marked MADV_FREE, so
/// that the kernel may take their pages back under memory pressure.
class LargeBlockCache {
 public:
  static LargeBlockCache& instance() {
    static LargeBlockCache* cache = new LargeBlockCache;  // immortal: static vectors free late
    return *cache;
  }
  void* take(std::size_t len) {
    const std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < count_; ++i)
      if (blocks_[i].len == len) {
        void* p = blocks_[i].p;
        blocks_[i] = blocks_[--count_];
        bytes_ -= len;
        if (len < kHugePage) small_bytes_ -= len;
        return p;
      }
    return nullptr;
  }
  bool put(void* p, std::size_t len) {
    const std::lock_guard lock(mutex_);
    if (count_ == kMaxCachedBlocks || bytes_ + len > kMaxCachedBytes) return false;
    if (len < kHugePage) {
      // Small blocks stay as they are: MADV_FREE on 4 KiB pages cost ~70 us a call on the VM
      // measured (a TLB flush, and the pages' dirty bits to set again), more than reusing saves
      // on a small build. They are bounded apart from the big ones.
      if (small_bytes_ + len > kMaxCachedSmallBytes) return false;
      small_bytes_ += len;
    } else {
      madvise(p, len, MADV_FREE);  // whole huge pages: the kernel may reclaim them under pressure
    }
    blocks_[count_++] = {p, len};
    bytes_ += len;
    return true;
  }
  /// Unmaps every cached block.
  void release() {
    const std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < count_; ++i) munmap(blocks_[i].p, blocks_[i].len);
    count_ = bytes_ = small_bytes_ = 0;
  }
  std::size_t cached_bytes() {
    const std::lock_guard lock(mutex_);
    return bytes_;
  }

 private:
  struct Block {
    void* p;
    std::size_t len;
  };
  std::mutex mutex_;
  std::array<Block, kMaxCachedBlocks> blocks_{};
  std::size_t count_ = 0, bytes_ = 0, small_bytes_ = 0;
};
#endif

/// Allocates n bytes: for n >= kLargeBlock (Linux, no sanitizer) a block from the cache or a
/// new private mapping (from 2 MiB on aligned to 2 MiB and advised for transparent huge pages),
/// else operator new. Throws std::bad_alloc on failure, like operator new.
inline void* large_allocate(std::size_t n) {
#ifdef KERF_LARGE_PAGES
  if (n >= kLargeBlock) {
    const std::size_t len = large_block_length(n);
    if (void* p = LargeBlockCache::instance().take(len)) return p;
    if (len < kHugePage) {
      void* p = mmap(nullptr, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      return p;
    }
    // Map one huge page more and unmap the unaligned ends: the kernel backs a range with huge
    // pages only where it covers whole aligned 2 MiB pages.
    void* raw = mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto base = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t start = (base + kHugePage - 1) & ~(kHugePage - 1);
    if (start > base) munmap(raw, start - base);
    if (const std::uintptr_t end = base + len + kHugePage; end > start + len)
      munmap(reinterpret_cast<void*>(start + len), end - (start + len));
    madvise(reinterpret_cast<void*>(start), len, MADV_HUGEPAGE);  // advice: failure is harmless
    return reinterpret_cast<void*>(start);
  }
#endif
  return ::operator new(n);
}

/// Frees a block from large_allocate(n) with the same n.
inline void large_deallocate(void* p, std::size_t n) noexcept {
#ifdef KERF_LARGE_PAGES
  if (n >= kLargeBlock) {
    const std::size_t len = large_block_length(n);
    if (!LargeBlockCache::instance().put(p, len)) munmap(p, len);
    return;
  }
#endif
  ::operator delete(p, n);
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
