// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An allocator for kerf's large scratch arrays. Blocks of at least kMapMinBytes are mappings of
// their own on transparent huge pages, unmapped when freed (map_block, below); during a call that
// holds a CallScope, blocks from kArenaMinBytes below that come from the call's arena of 2 MiB
// chunks (CallArena); the others come
// from operator new, as with std::allocator, and those of at least kHugeAdviceBytes among them
// (where blocks are not mapped, and the first block of each size class) get huge-page advice
// over the whole 2 MiB pages inside. Filling a large block so takes a page fault per 2 MiB
// instead of one per 4 KiB, and nothing is held after the call but at most kSpareChunks arena
// chunks (4 MiB in the process) unless a kerf::ScratchMemory asks for more. Private to src/. docs/memory.md gives the measurements.

#include <algorithm>
#include <array>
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

#ifdef KERF_ASAN
#include <sanitizer/asan_interface.h>

#include <cstdio>
#include <cstdlib>
// The free parts of a call's arena are poisoned, so AddressSanitizer still sees a block's
// overflow into its neighbour and a use after free (until the block is reused).
#define KERF_POISON(p, n) ASAN_POISON_MEMORY_REGION(p, n)
#define KERF_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION(p, n)
#else
#define KERF_POISON(p, n) ((void)0)
#define KERF_UNPOISON(p, n) ((void)0)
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

/// Size classes of the block cache and of a call's arena: four per power of two from `base`,
/// class c holding base·2^⌊c/4⌋·(1 + (c mod 4)/4) bytes.
inline std::size_t quarter_class_bytes(std::size_t base, int c) {
  const std::size_t b = base << (c / 4);
  return b + b / 4 * static_cast<std::size_t>(c % 4);
}
/// The smallest such class holding n bytes, for base <= n (and n within the classes used).
inline int quarter_class(std::size_t base, std::size_t n) {
  int c = 4 * std::max(0, static_cast<int>(std::bit_width((n - 1) / base)) - 1);
  while (quarter_class_bytes(base, c) < n) ++c;
  return c;
}
/// A freed block serves a request of its class or of one up to kTakeUp classes smaller (less
/// than twice as large: a block freed by one stage serves the next stage's slightly smaller
/// arrays).
inline constexpr int kTakeUp = 3;

class BlockCache {
 public:
  static constexpr int kClasses = 4 * 40;  // up to 2^58 bytes
  static std::size_t class_bytes(int c) { return quarter_class_bytes(kCacheMinBytes, c); }
  /// The smallest class whose blocks hold n bytes, for kCacheMinBytes <= n <= class_bytes(kClasses - 1)
  /// (cached_class below keeps to that).
  static int size_class(std::size_t n) { return quarter_class(kCacheMinBytes, n); }
  /// A kept block of class c, or of one of the next kTakeUp classes; its class in `got`;
  /// nullptr when there is none.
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

/// True the first time a block of class c is allocated in the process. Before that block is
/// mapped, a block of its size is taken from operator new and given back untouched: an
/// allocator that adapts to the sizes it sees freed (glibc raises its mmap and trim thresholds
/// to them, so that the caller's own medium-sized arrays are served from a heap that stays
/// backed) keeps seeing each size once, as when every block came from operator new. (Until the
/// fourteenth session that first block itself came from operator new and was used: in 4 KiB
/// pages, which made the first planar map of a process fault ~3,000 times, docs/memory.md.)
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

/// Blocks of kArenaMinBytes and more carry a header of kBlockHeader bytes before the memory
/// handed out (a kept block may serve a smaller request of a lower class): the size class (int,
/// offset 0; -1 for kPlain blocks), the kind of block (BlockKind, int, offset 4) and, while kept,
/// when it was kept (uint64, offset 8), or for a block in a call's arena, the arena (offset 8) and,
/// while free, the next free block of its class (offset 16).
inline constexpr std::size_t kBlockHeader = 64;

/// Block kinds, in a header's int at offset 4.
enum BlockKind : int { kFromNew = 0, kMapped = 1, kInArena = 2, kPlain = 3 };

/// Frees a block of class c (its header's address) the way it was allocated.
inline void free_block(void* p, int c) noexcept {
  if (static_cast<const int*>(p)[1] == kMapped) unmap_block(p, BlockCache::class_bytes(c));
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

/// A call's arena (docs/memory.md, "A call's arena"). While a CallScope lives on a thread,
/// blocks of kArenaMinBytes up to kMapMinBytes allocated on that thread are carved out of
/// 2 MiB chunks (LargeAllocator blocks themselves: huge-page mappings, or kept by a
/// kerf::ScratchMemory), and a block freed on the thread during the scope is reused for the next
/// request of its size class (or up to three classes smaller); the chunks go back when the
/// outermost scope ends and every block in them has been freed, whichever comes last. So a
/// call's medium-sized scratch costs a fault per 2 MiB however glibc would have trimmed its heap.
/// Up to kSpareChunks released chunks are kept in the process for the next arenas (docs/memory.md,
/// "Spare chunks"): a caller building small maps one after another does not map, zero and unmap
/// fresh 2 MiB pages each time (a fifth of a 2,000-segment map's build). Nothing else is held
/// after the call.
inline constexpr std::size_t kArenaMinBytes = std::size_t{16} << 10;
inline constexpr std::size_t kArenaChunk = kHugePage - kBlockHeader;  // a chunk's request: class 2 MiB
inline constexpr int kSpareChunks = 2;  // at most 4 MiB held between calls, in the whole process

class CallArena {
 public:
  static constexpr int kClasses = 4 * 8;  // 16 KiB up to 4 MiB; blocks are at most 1 MiB + header
  /// The bytes a block of class c holds for its user (four classes per power of two), and with
  /// its header: a request of a power of two bytes, the commonest, fills its class.
  static std::size_t user_bytes(int c) { return quarter_class_bytes(kArenaMinBytes, c); }
  static std::size_t class_bytes(int c) { return user_bytes(c) + kBlockHeader; }
  /// The smallest class holding n user bytes, for kArenaMinBytes <= n (serves() keeps to that).
  static int size_class(std::size_t n) { return quarter_class(kArenaMinBytes, n); }
  /// Whether an n-byte request (without header) is served by an arena.
  static bool serves(std::size_t n) { return n >= kArenaMinBytes && n + kBlockHeader <= kMapMinBytes; }

  /// The arena of the calling thread's outermost CallScope (made on first use), or nullptr.
  static CallArena* active() {
    State& s = state();
    if (s.depth == 0) return nullptr;
    if (!s.arena) s.arena = new CallArena;
    return s.arena;
  }
  /// A block of at least n + kBlockHeader bytes (its header's address), on the owning thread.
  void* allocate(std::size_t n);
  /// Frees a block (its header's address), on any thread.
  void free(void* p) noexcept;

  /// Scopes alive on the calling thread; the arena outlives the outermost one until its last
  /// block is freed.
  static void enter() noexcept { ++state().depth; }
  static void leave() noexcept {
    State& s = state();
    if (--s.depth == 0 && s.arena) {
      CallArena* a = std::exchange(s.arena, nullptr);
      a->unref();
    }
  }
  /// Arenas not yet released, and arenas made, in the process (for tests).
  static std::size_t alive() { return alive_count().load(std::memory_order_relaxed); }
  static std::size_t made() { return made_count().load(std::memory_order_relaxed); }
  /// Chunks held by the calling thread's arena now (for tests).
  static std::size_t chunks_held() {
    State& s = state();
    return s.arena ? s.arena->chunks_.size() : 0;
  }
  /// Released chunks kept in the process for the next arenas (at most kSpareChunks).
  static std::size_t spare_chunks() {
    std::size_t n = 0;
    for (const auto& s : spares()) n += s.load(std::memory_order_relaxed) != nullptr;
    return n;
  }

 private:
  struct State {
    int depth = 0;
    CallArena* arena = nullptr;
  };
  static State& state() noexcept {
    thread_local State s;  // trivially destructible
    return s;
  }
  // Slots of the spare chunks, taken and given back by atomic exchange (any thread may release).
  static std::array<std::atomic<void*>, kSpareChunks>& spares() noexcept {
    static std::array<std::atomic<void*>, kSpareChunks> s{};
    return s;
  }
  static void* take_spare() noexcept {
    for (auto& s : spares())
      if (s.load(std::memory_order_relaxed))
        if (void* chunk = s.exchange(nullptr, std::memory_order_acquire)) return chunk;
    return nullptr;
  }
  static bool give_spare(void* chunk) noexcept {
    for (auto& s : spares()) {
      void* empty = nullptr;
      if (s.compare_exchange_strong(empty, chunk, std::memory_order_release, std::memory_order_relaxed)) return true;
    }
    return false;
  }
  static std::atomic<std::size_t>& alive_count() noexcept {
    static std::atomic<std::size_t> n{0};
    return n;
  }
  static std::atomic<std::size_t>& made_count() noexcept {
    static std::atomic<std::size_t> n{0};
    return n;
  }
  CallArena() noexcept {
    alive_count().fetch_add(1, std::memory_order_relaxed);
    made_count().fetch_add(1, std::memory_order_relaxed);
  }
  void unref() noexcept {
    if (refs_.fetch_sub(1, std::memory_order_acq_rel) == 1) release();
  }
  void release() noexcept;
  // Free blocks of each class, linked through their headers (offset 16).
  void* free_[kClasses] = {};
  std::vector<void*> chunks_;
  unsigned char* bump_ = nullptr;  // the rest of the newest chunk
  std::size_t left_ = 0;
  std::atomic<std::size_t> refs_{1};  // live blocks, and one while the scope lasts
};

/// Makes the calling thread's LargeAllocator blocks of kArenaMinBytes up to kMapMinBytes come
/// from a call's arena while it lives (the outermost scope's; scopes nest).
struct CallScope {
  CallScope() noexcept { CallArena::enter(); }
  ~CallScope() { CallArena::leave(); }
  CallScope(const CallScope&) = delete;
  CallScope& operator=(const CallScope&) = delete;
};

/// Allocates n bytes: from the thread's call arena (CallArena), a kept block (BlockCache), a
/// mapping of its own (map_block) or operator new, advised MADV_HUGEPAGE over the whole huge pages
/// inside from kHugeAdviceBytes on (Linux). Throws std::bad_alloc on failure.
inline void* large_allocate(std::size_t n) {
  if (n < kArenaMinBytes) return ::operator new(n);
  if (CallArena::serves(n)) {
    if (CallArena* a = CallArena::active()) return static_cast<unsigned char*>(a->allocate(n)) + kBlockHeader;
  }
  const int c = cached_class(n);
  if (c < 0) {
    if (n > static_cast<std::size_t>(-1) - kBlockHeader) throw std::bad_alloc();
    void* p = ::operator new(n + kBlockHeader);
    static_cast<int*>(p)[0] = -1;
    static_cast<int*>(p)[1] = kPlain;
    return static_cast<unsigned char*>(p) + kBlockHeader;
  }
  int got = c;
  void* p = nullptr;
  BlockCache* cache = BlockCache::get();
  if (cache) {
    cache->used();
    if (cache->kept() > 0) p = cache->take(c, got);
  }
  if (!p) {
    const std::size_t bytes = BlockCache::class_bytes(c);
    if (bytes >= kMapMinBytes && map_blocks()) {
      if (first_of_class(c)) {
        void* volatile seen = ::operator new(bytes);  // untouched: the allocator sees the size freed
        ::operator delete(seen);
      }
      if ((p = map_block(bytes))) static_cast<int*>(p)[1] = kMapped;
    }
    if (!p) {
      p = ::operator new(bytes);
      static_cast<int*>(p)[1] = kFromNew;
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
  if (n < kArenaMinBytes) return large_free(q, n);
  void* p = static_cast<unsigned char*>(q) - kBlockHeader;
  KERF_UNPOISON(p, kBlockHeader);  // an arena block's header is poisoned while it is handed out
  const int kind = static_cast<const int*>(p)[1];
  if (kind == kInArena) {
#ifdef KERF_ASAN
    if (__asan_address_is_poisoned(q)) {  // freed already, and not handed out since
      std::fputs("kerf: an arena block freed twice\n", stderr);
      std::abort();
    }
#endif
    return (*static_cast<CallArena* const*>(static_cast<void*>(static_cast<unsigned char*>(p) + 8)))->free(p);
  }
  if (kind == kPlain) return large_free(p, n + kBlockHeader);
  const int c = *static_cast<const int*>(p);
  try {
    if (BlockCache* cache = BlockCache::get(); cache && cache->keep(p, c)) return;
  } catch (...) {  // no room to note the block: free it
  }
  free_block(p, c);
}

inline void* CallArena::allocate(std::size_t n) {
  const int c = size_class(n);
  int got = -1;
  unsigned char* p = nullptr;
  for (int k = c; k <= std::min(c + kTakeUp, kClasses - 1); ++k) {
    if (!free_[k]) continue;
    p = static_cast<unsigned char*>(free_[k]);
    KERF_UNPOISON(p, kBlockHeader);
    free_[k] = *reinterpret_cast<void**>(p + 16);
    got = k;
    break;
  }
  if (!p) {
    const std::size_t bytes = class_bytes(c);
    if (left_ < bytes) {
      chunks_.reserve(chunks_.size() + 1);  // may throw: before the chunk, so it cannot leak
      void* chunk = take_spare();
      if (!chunk) chunk = large_allocate(kArenaChunk);
      chunks_.push_back(chunk);
      bump_ = static_cast<unsigned char*>(chunk);
      left_ = kArenaChunk;
      KERF_POISON(bump_, left_);
    }
    p = bump_;
    bump_ += bytes;
    left_ -= bytes;
    got = c;
    KERF_UNPOISON(p, kBlockHeader);
  }
  refs_.fetch_add(1, std::memory_order_relaxed);
  static_cast<int*>(static_cast<void*>(p))[0] = got;
  static_cast<int*>(static_cast<void*>(p))[1] = kInArena;
  *reinterpret_cast<CallArena**>(p + 8) = this;
  KERF_POISON(p, kBlockHeader);  // a write just before the block is an overflow
  KERF_UNPOISON(p + kBlockHeader, n);
  return p;
}

inline void CallArena::free(void* p) noexcept {
  if (state().arena == this) {  // the owning thread, its scope alive: keep for reuse
    auto* b = static_cast<unsigned char*>(p);
    const int c = *static_cast<const int*>(p);
    *reinterpret_cast<void**>(b + 16) = free_[c];
    free_[c] = p;
    KERF_POISON(b, class_bytes(c));
  }
  unref();
}

inline void CallArena::release() noexcept {
  for (void* chunk : chunks_) {
    KERF_UNPOISON(chunk, kArenaChunk);
    if (!give_spare(chunk)) large_deallocate(chunk, kArenaChunk);
  }
  alive_count().fetch_sub(1, std::memory_order_relaxed);
  delete this;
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
