// SPDX-License-Identifier: GPL-3.0-or-later
// The allocator of kerf's large scratch arrays (src/large_alloc.h): every block holds its bytes,
// and the huge-page advice covers exactly the whole 2 MiB pages inside a block.
#include "large_alloc.h"
#include "test_util.h"

#include <kerf/fabricate.h>
#include <kerf/memory.h>

#include <gtest/gtest.h>

#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <fstream>
#include <optional>
#include <string>
#include <random>
#include <thread>

namespace kerf::detail {
namespace {

// Writes a pattern over the whole block (one byte per 64, and the last) and reads it back.
void fill_and_check(unsigned char* p, std::size_t n, unsigned char seed) {
  for (std::size_t i = 0; i < n; i += 64) p[i] = static_cast<unsigned char>(seed + i / 64);
  p[n - 1] = seed;
  for (std::size_t i = 0; i + 1 < n; i += 64) ASSERT_EQ(p[i], static_cast<unsigned char>(seed + i / 64)) << i;
  ASSERT_EQ(p[n - 1], seed);
}

TEST(LargeAlloc, BlocksOfEverySizeHoldTheirBytes) {
  for (const std::size_t n : {std::size_t{1}, std::size_t{4096}, kHugePage - 1, kHugePage, kHugeAdviceBytes - 1,
                              kHugeAdviceBytes, kHugeAdviceBytes + 7, std::size_t{40} << 20}) {
    auto* p = static_cast<unsigned char*>(large_allocate(n));
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % alignof(std::max_align_t), 0u);
    fill_and_check(p, n, static_cast<unsigned char>(n));
    large_deallocate(p, n);
  }
}

// The advised range is the largest run of whole aligned huge pages inside the block.
TEST(LargeAlloc, AdviceCoversExactlyTheWholeHugePagesInside) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 20000; ++i) {
    const std::uintptr_t b = rng() % (std::uintptr_t{1} << 40), n = rng() % (std::uintptr_t{5} * kHugePage);
    const auto [s, e] = huge_pages_inside(reinterpret_cast<const void*>(b), n);
    ASSERT_LE(s, e);
    if (s == e) {  // no whole huge page fits: the first aligned boundary leaves less than one
      const std::uintptr_t first = (b + kHugePage - 1) / kHugePage * kHugePage;
      ASSERT_GT(first + kHugePage, b + n) << b << " " << n;
      continue;
    }
    ASSERT_EQ(s % kHugePage, 0u);
    ASSERT_EQ(e % kHugePage, 0u);
    ASSERT_GE(s, b);
    ASSERT_LE(e, b + n);
    ASSERT_LT(s - b, kHugePage);        // nothing aligned left out before s
    ASSERT_LT(b + n - e, kHugePage);    // nor after e
  }
}

// Where blocks are mapped (Linux with transparent huge pages, no AddressSanitizer), every block
// of a class of at least kMapMinBytes, the first of its class included, is a mapping of its own:
// 2 MiB aligned (the header at the start of a huge page) and a whole number of huge pages long,
// its bytes intact; freed, it is unmapped, and the next block of its class is mapped again.
TEST(LargeAlloc, LargeBlocksAreHugePageMappingsOfTheirOwn) {
  for (const std::size_t n : {kMapMinBytes - kBlockHeader, kMapMinBytes, kHugePage + 1, std::size_t{5} << 20, std::size_t{33} << 20}) {
    const int c = cached_class(n);
    ASSERT_GE(c, 0);
    ASSERT_GE(BlockCache::class_bytes(c), kMapMinBytes);
    ASSERT_GE(mapped_length(BlockCache::class_bytes(c)), BlockCache::class_bytes(c));
    ASSERT_EQ(mapped_length(BlockCache::class_bytes(c)) % kHugePage, 0u);
    for (int round = 0; round < 3; ++round) {  // the first of the class (if no other test took it), then more
      auto* p = static_cast<unsigned char*>(large_allocate(n));
      const unsigned char* header = p - kBlockHeader;
      const int mapped = reinterpret_cast<const int*>(header)[1];
      EXPECT_EQ(reinterpret_cast<const int*>(header)[0], c);
      EXPECT_EQ(mapped, map_blocks() ? 1 : 0) << n << " round " << round;
      if (mapped) {
        EXPECT_EQ(reinterpret_cast<std::uintptr_t>(header) % kHugePage, 0u);
      }
      fill_and_check(p, n, static_cast<unsigned char>(round + 1));
      large_deallocate(p, n);
    }
  }
#if defined(KERF_LARGE_PAGES) && !defined(KERF_ASAN)
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(f, modes);
  if (!modes.empty()) {
    EXPECT_EQ(map_blocks(), modes.find("[never]") == std::string::npos) << modes;
  }
#else
  EXPECT_FALSE(map_blocks());
#endif
  EXPECT_EQ(mapped_length(1), kHugePage);
  EXPECT_EQ(mapped_length(kHugePage), kHugePage);
  EXPECT_EQ(mapped_length(kHugePage + 1), 2 * kHugePage);
}

// The first block of a class is mapped like the others, yet the C allocator still sees its size
// freed once: glibc raises its mmap threshold to it, so the caller's own arrays of that size then
// come from its heap instead of mappings of their own, as when that first block came from
// operator new and was used (in 4 KiB pages).
TEST(LargeAlloc, FirstBlockOfAClassIsMappedAndGlibcStillSeesItsSize) {
#if defined(__GLIBC__) && defined(KERF_LARGE_PAGES) && !defined(KERF_ASAN)
  if (!map_blocks()) GTEST_SKIP() << "blocks are not mapped here";
  const std::size_t n = std::size_t{24} << 20;      // a class no other test here uses, under glibc's 32 MiB cap
  const std::size_t probe = std::size_t{20} << 20;  // a caller's array below it
  auto own_mappings = [] { return mallinfo2().hblks; };
  // The first probe stays allocated until the end: freeing it would raise the threshold itself.
  std::size_t before = own_mappings();
  void* volatile first = std::malloc(probe);
  if (own_mappings() == before) {
    std::free(first);
    GTEST_SKIP() << "glibc's mmap threshold is already above the probe";
  }
  void* p = large_allocate(n);
  EXPECT_EQ(reinterpret_cast<const int*>(static_cast<unsigned char*>(p) - kBlockHeader)[1], kMapped);
  fill_and_check(static_cast<unsigned char*>(p), n, 7);
  large_deallocate(p, n);
  before = own_mappings();
  void* volatile second = std::malloc(probe);
  EXPECT_EQ(own_mappings(), before) << "glibc mapped the array on its own: it never saw the class's size freed";
  std::free(second);
  std::free(first);
#else
  GTEST_SKIP() << "glibc with huge-page blocks only";
#endif
}

TEST(LargeAlloc, VectorsStartValueInitialised) {
  const std::size_t n = (std::size_t{6} << 20) / sizeof(std::uint32_t);
  for (int round = 0; round < 3; ++round) {
    LargeVector<std::uint32_t> v(n);
    std::size_t nonzero = 0;
    for (std::uint32_t x : v) nonzero += x != 0;
    EXPECT_EQ(nonzero, 0u);
    for (auto& x : v) x = 0xabababab;  // dirty the block for the next round's allocation
  }
}

TEST(LargeAlloc, ThreadsAllocatingAndFreeingConcurrentlyKeepTheirBytes) {
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < 4; ++t)
    threads.emplace_back([t] {
      std::optional<ScratchMemory> keep;  // half the threads keep their blocks
      if (t % 2) keep.emplace();
      std::mt19937_64 rng(t + 1);
      std::uniform_int_distribution<std::size_t> size(1, std::size_t{9} << 20);
      for (int i = 0; i < 40; ++i) {
        const std::size_t n = size(rng);
        auto* p = static_cast<unsigned char*>(large_allocate(n));
        fill_and_check(p, n, static_cast<unsigned char>(t * 61 + i));
        large_deallocate(p, n);
      }
    });
  for (auto& th : threads) th.join();
}

// Size classes: the smallest class holding n, four per power of two.
TEST(ScratchMemory, SizeClassesHoldTheirRequests) {
  for (std::size_t n = kCacheMinBytes; n < (std::size_t{1} << 34); n += n / 7 + 1) {
    const int c = BlockCache::size_class(n);
    ASSERT_GE(c, 0);
    ASSERT_GE(BlockCache::class_bytes(c), n);
    if (c > 0) {
      ASSERT_LT(BlockCache::class_bytes(c - 1), n);
    }
    ASSERT_LE(BlockCache::class_bytes(c), n + n / 4 + 1);
  }
}

// Requests near the size limit fail as operator new fails, with or without the cache: the
// header must not wrap the size around to a small block.
TEST(ScratchMemory, AbsurdSizesThrow) {
#ifdef KERF_ASAN  // from large_alloc.h
  GTEST_SKIP() << "AddressSanitizer reports absurd allocation sizes instead of throwing";
#endif
  ScratchMemory keep;
  for (const std::size_t n : {static_cast<std::size_t>(-1), static_cast<std::size_t>(-1) - kBlockHeader / 2, std::size_t{1} << 62})
    EXPECT_THROW(large_allocate(n), std::bad_alloc) << n;
}

TEST(ScratchMemory, NothingIsKeptWithoutOne) {
  for (int i = 0; i < 4; ++i) {
    LargeVector<double> v(std::size_t{1} << 17);  // 1 MiB
    v[0] = i;
  }
  EXPECT_EQ(ScratchMemory::kept_bytes(), 0u);
}

// With one alive, the second and later blocks of a class freed are kept and handed out again
// (the first goes back to operator delete); a kept block serves a request up to three classes
// smaller and is kept again under its own class; everything goes when the last one ends.
TEST(ScratchMemory, FreedBlocksAreReusedWhileOneLives) {
  const std::size_t n = std::size_t{3} << 20;
  {
    ScratchMemory keep;
    {
      ScratchMemory nested;
      for (int i = 0; i < 2; ++i) large_deallocate(large_allocate(n), n);
      EXPECT_GE(ScratchMemory::kept_bytes(), n);
    }
    EXPECT_GE(ScratchMemory::kept_bytes(), n);  // the outer one still lives
    const std::size_t kept = ScratchMemory::kept_bytes();
    auto* p = static_cast<unsigned char*>(large_allocate(n));
    EXPECT_EQ(ScratchMemory::kept_bytes(), kept - BlockCache::class_bytes(BlockCache::size_class(n + kBlockHeader)));
    fill_and_check(p, n, 7);
    large_deallocate(p, n);
    EXPECT_EQ(ScratchMemory::kept_bytes(), kept);
    // A smaller request, one class down: the same block, written whole, kept again.
    const std::size_t m = n - n / 5;
    ASSERT_LT(BlockCache::size_class(m + kBlockHeader), BlockCache::size_class(n + kBlockHeader));
    auto* q = static_cast<unsigned char*>(large_allocate(m));
    EXPECT_EQ(q, p);
    fill_and_check(q, m, 9);
    large_deallocate(q, m);
    EXPECT_EQ(ScratchMemory::kept_bytes(), kept);
    // Far smaller requests do not take it.
    auto* r = static_cast<unsigned char*>(large_allocate(n / 4));
    EXPECT_NE(r, p);
    large_deallocate(r, n / 4);
  }
  EXPECT_EQ(ScratchMemory::kept_bytes(), 0u);
}

TEST(ScratchMemory, KeepsAtMostItsCapAndForgetsBlocksNotReused) {
  ScratchMemory keep;
  const std::size_t n = std::size_t{40} << 20;
  std::vector<void*> blocks;
  for (int i = 0; i < 12; ++i) blocks.push_back(large_allocate(n));
  for (void* p : blocks) large_deallocate(p, n);
  EXPECT_GT(ScratchMemory::kept_bytes(), 0u);
  EXPECT_LE(ScratchMemory::kept_bytes(), kCacheMaxBytes);
  // More than kMaxAge allocations of another size: the 40 MiB blocks, not reused, go back.
  const std::size_t small = std::size_t{300} << 10;
  for (std::uint64_t i = 0; i <= BlockCache::kMaxAge + 64; ++i) large_deallocate(large_allocate(small), small);
  EXPECT_LT(ScratchMemory::kept_bytes(), n);
}

// A call's arena (CallScope): which requests it serves, reuse within the call, release after it.
// The kind in a block's header (an arena block's header stays poisoned under ASan).
int kind_of(void* q) {
  auto* h = static_cast<unsigned char*>(q) - kBlockHeader;
#ifdef KERF_ASAN
  const bool poisoned = __asan_address_is_poisoned(h + 4);
  KERF_UNPOISON(h, kBlockHeader);
  const int k = reinterpret_cast<const int*>(h)[1];
  if (poisoned) KERF_POISON(h, kBlockHeader);
  return k;
#else
  return reinterpret_cast<const int*>(h)[1];
#endif
}

TEST(CallArena, ClassesHoldTheirRequestsAndFitAChunk) {
  for (std::size_t n = kArenaMinBytes; CallArena::serves(n); n += n / 9 + 1) {
    const int c = CallArena::size_class(n);
    ASSERT_LT(c, CallArena::kClasses);
    ASSERT_GE(CallArena::user_bytes(c), n);
    if (c > 0) {
      ASSERT_LT(CallArena::user_bytes(c - 1), n);
    }
    ASSERT_LE(CallArena::user_bytes(c), n + n / 4 + 1);
    ASSERT_LE(CallArena::class_bytes(c), kArenaChunk);
  }
  EXPECT_EQ(CallArena::size_class(std::size_t{1} << 16), 8);  // a power of two fills its class
  EXPECT_FALSE(CallArena::serves(kArenaMinBytes - 1));
  EXPECT_FALSE(CallArena::serves(kMapMinBytes - kBlockHeader + 1));
}

TEST(CallArena, ServesItsRangeOnlyWithinAScope) {
  const std::size_t alive = CallArena::alive();
  const std::size_t n = std::size_t{40} << 10;
  void* outside = large_allocate(n);
  EXPECT_EQ(kind_of(outside), kPlain);
  {
    CallScope scope;
    EXPECT_EQ(CallArena::alive(), alive);  // made on first use only
    void* small = large_allocate(kArenaMinBytes - 1);
    EXPECT_EQ(CallArena::alive(), alive);
    auto* p = static_cast<unsigned char*>(large_allocate(n));
    EXPECT_EQ(kind_of(p), kInArena);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % alignof(std::max_align_t), 0u);
    EXPECT_EQ(CallArena::alive(), alive + 1);
    fill_and_check(p, n, 3);
    auto* big = static_cast<unsigned char*>(large_allocate(kMapMinBytes));
    EXPECT_NE(kind_of(big), kInArena);
    large_deallocate(big, kMapMinBytes);
    // Freed within the scope: the next request of the class (or up to three smaller) reuses it.
    large_deallocate(p, n);
    auto* q = static_cast<unsigned char*>(large_allocate(n - n / 8));
    EXPECT_EQ(q, p);
    fill_and_check(q, n - n / 8, 5);
    large_deallocate(q, n - n / 8);
    large_deallocate(small, kArenaMinBytes - 1);
    EXPECT_EQ(CallArena::chunks_held(), 1u);
  }
  EXPECT_EQ(CallArena::alive(), alive);  // released with its scope
  EXPECT_EQ(CallArena::chunks_held(), 0u);
  large_deallocate(outside, n);
}

// Blocks of random sizes in one call: each holds its bytes, none overlaps another, and freed
// blocks are reused; the chunks held stay within twice the bytes live at the peak.
TEST(CallArena, BlocksHoldTheirBytesAndNeverOverlap) {
  const std::size_t alive = CallArena::alive();
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::size_t> size(kArenaMinBytes, kMapMinBytes - kBlockHeader);
  struct Block {
    unsigned char* p;
    std::size_t n;
    unsigned char seed;
  };
  {
    CallScope scope;
    std::vector<Block> live;
    std::size_t bytes = 0, peak = 0;
    for (int i = 0; i < 400; ++i) {
      if (!live.empty() && rng() % 2) {  // free a random block, after checking its bytes
        const std::size_t k = rng() % live.size();
        const Block b = live[k];
        for (std::size_t j = 0; j < b.n; j += 509) ASSERT_EQ(b.p[j], static_cast<unsigned char>(b.seed + j)) << i;
        large_deallocate(b.p, b.n);
        bytes -= b.n;
        live.erase(live.begin() + static_cast<std::ptrdiff_t>(k));
        continue;
      }
      const std::size_t n = size(rng) >> (rng() % 6);
      const std::size_t m = std::max(n, kArenaMinBytes);
      auto* p = static_cast<unsigned char*>(large_allocate(m));
      ASSERT_EQ(kind_of(p), kInArena);
      for (const Block& b : live) ASSERT_TRUE(p + m <= b.p - kBlockHeader || b.p + b.n <= p - kBlockHeader) << i;
      const auto seed = static_cast<unsigned char>(i);
      for (std::size_t j = 0; j < m; j += 509) p[j] = static_cast<unsigned char>(seed + j);
      live.push_back({p, m, seed});
      peak = std::max(peak, bytes += m);
    }
    EXPECT_LE(CallArena::chunks_held() * kArenaChunk, 2 * peak + 2 * kArenaChunk);
    for (const Block& b : live) large_deallocate(b.p, b.n);
  }
  EXPECT_EQ(CallArena::alive(), alive);
}

// Released chunks are kept for the next arenas, at most kSpareChunks in the process whatever
// the arenas released, and serve the next scopes (on any thread) before any fresh chunk.
TEST(CallArena, SpareChunksServeTheNextCallsAndAreBounded) {
  const std::size_t n = std::size_t{700} << 10;  // at most two in a chunk
  {
    CallScope scope;
    std::vector<unsigned char*> blocks;
    for (int i = 0; i < 2 * (kSpareChunks + 1); ++i) blocks.push_back(static_cast<unsigned char*>(large_allocate(n)));
    for (std::size_t i = 0; i < blocks.size(); ++i) fill_and_check(blocks[i], n, static_cast<unsigned char>(i));
    EXPECT_GE(CallArena::chunks_held(), static_cast<std::size_t>(kSpareChunks + 1));
    for (unsigned char* b : blocks) large_deallocate(b, n);
  }
  EXPECT_EQ(CallArena::spare_chunks(), static_cast<std::size_t>(kSpareChunks));  // the rest went back
  for (int round = 0; round < 3; ++round) {
    auto use = [&] {
      CallScope scope;
      auto* p = static_cast<unsigned char*>(large_allocate(n));
      EXPECT_EQ(kind_of(p), kInArena);
      EXPECT_EQ(CallArena::spare_chunks(), static_cast<std::size_t>(kSpareChunks - 1));  // taken, not made
      fill_and_check(p, n, static_cast<unsigned char>(7 + round));
      large_deallocate(p, n);
    };
    if (round == 1) std::thread(use).join();
    else use();
    EXPECT_EQ(CallArena::spare_chunks(), static_cast<std::size_t>(kSpareChunks));
  }
}

// A block that outlives its call keeps the arena until it is freed, on any thread; scopes nest.
TEST(CallArena, OutlivesItsScopeWhileABlockLives) {
  const std::size_t alive = CallArena::alive();
  const std::size_t n = std::size_t{100} << 10;
  unsigned char* kept = nullptr;
  {
    CallScope outer;
    {
      CallScope inner;
      kept = static_cast<unsigned char*>(large_allocate(n));
      fill_and_check(kept, n, 1);
    }
    EXPECT_EQ(CallArena::alive(), alive + 1);  // the inner scope's end releases nothing
    void* other = large_allocate(n);
    EXPECT_EQ(CallArena::chunks_held(), 1u);  // the same arena
    std::thread([&] { large_deallocate(other, n); }).join();  // freed on another thread
  }
  EXPECT_EQ(CallArena::alive(), alive + 1);
  fill_and_check(kept, n, 2);
  std::thread([&] { large_deallocate(kept, n); }).join();
  EXPECT_EQ(CallArena::alive(), alive);
}

// A whole fab job (every stage holds a scope; the checks run on two threads): the stages use
// arenas, and none is left when the job returns, so no scratch block escaped into a result.
TEST(CallArena, AFabJobLeavesNoArenaBehind) {
  const std::size_t alive = CallArena::alive(), made = CallArena::made();
  auto job = test::fab_jigsaw("jigsawR-hexagonal_puzzle.svg", 2);
  if (!job) GTEST_SKIP() << "corpus missing";
  auto& fab = *job;
  ASSERT_TRUE(fab.has_value()) << fab.error().message;
  EXPECT_EQ(fab->pieces.size(), 91u);
  EXPECT_GT(CallArena::made(), made);
  EXPECT_EQ(CallArena::alive(), alive);
}

#ifdef KERF_ASAN
// Under AddressSanitizer the parts of a chunk not handed out are poisoned: a block's neighbour,
// its header, and a block once freed.
TEST(CallArena, FreeMemoryIsPoisonedUnderAddressSanitizer) {
  CallScope scope;
  const std::size_t n = std::size_t{20} << 10;
  auto* p = static_cast<unsigned char*>(large_allocate(n));
  EXPECT_FALSE(__asan_address_is_poisoned(p + n - 1));
  EXPECT_TRUE(__asan_address_is_poisoned(p + n));
  EXPECT_TRUE(__asan_address_is_poisoned(p - 1));
  large_deallocate(p, n);
  EXPECT_TRUE(__asan_address_is_poisoned(p));
  EXPECT_DEATH(large_deallocate(p, n), "freed twice");
}
#endif

}  // namespace
}  // namespace kerf::detail
