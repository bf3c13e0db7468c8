// SPDX-License-Identifier: GPL-3.0-or-later
// The allocator of kerf's large scratch arrays (src/large_alloc.h): every block holds its bytes,
// large blocks are aligned for huge pages and come back from a bounded cache.
#include "large_alloc.h"

#include <kerf/memory.h>

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <thread>

namespace kerf::detail {
namespace {

// Writes a pattern over the whole block (one byte per 64, and both ends) and reads it back.
void fill_and_check(unsigned char* p, std::size_t n, unsigned char seed) {
  for (std::size_t i = 0; i < n; i += 64) p[i] = static_cast<unsigned char>(seed + i / 64);
  p[n - 1] = seed;
  for (std::size_t i = 0; i + 1 < n; i += 64) ASSERT_EQ(p[i], static_cast<unsigned char>(seed + i / 64)) << i;
  ASSERT_EQ(p[n - 1], seed);
}

TEST(LargeAlloc, BlocksOfEverySizeHoldTheirBytes) {
  for (const std::size_t n : {std::size_t{1}, std::size_t{4096}, kLargeBlock - 1, kLargeBlock, kLargeBlock + 1,
                              kHugePage - 1, kHugePage, kHugePage + 7,
                              std::size_t{40} << 20}) {
    auto* p = static_cast<unsigned char*>(large_allocate(n));
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % alignof(std::max_align_t), 0u);
#ifdef KERF_LARGE_PAGES
    if (large_block_length(n) >= kHugePage && n >= kLargeBlock) {
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % kHugePage, 0u) << n;
    }
#endif
    fill_and_check(p, n, static_cast<unsigned char>(n));
    large_deallocate(p, n);
  }
}

TEST(LargeAlloc, BlockLengthsArePowersOfTwoCoveringTheRequest) {
  for (std::size_t n = kLargeBlock; n < (std::size_t{1} << 34); n = n * 3 / 2 + 1) {
    const std::size_t len = large_block_length(n);
    EXPECT_GE(len, n);
    EXPECT_LT(len, 2 * n);
    EXPECT_GE(len, kLargeBlock);
    EXPECT_EQ(len & (len - 1), 0u);
    if (len >= kHugePage) {
      EXPECT_EQ(len % kHugePage, 0u);
    }
  }
}

#ifdef KERF_LARGE_PAGES
TEST(LargeAlloc, FreedLargeBlocksAreReusedWithinTheCacheBounds) {
  LargeBlockCache& cache = LargeBlockCache::instance();
  cache.release();
  EXPECT_EQ(cache.cached_bytes(), 0u);
  void* a = large_allocate(3 << 20);
  large_deallocate(a, 3 << 20);
  EXPECT_EQ(cache.cached_bytes(), large_block_length(3 << 20));
  void* b = large_allocate((3 << 20) + 100);  // same length class: the same block
  EXPECT_EQ(a, b);
  EXPECT_EQ(cache.cached_bytes(), 0u);
  large_deallocate(b, (3 << 20) + 100);
  // Many blocks freed at once: the cache keeps at most its bounds and unmaps the rest.
  std::vector<void*> blocks;
  for (int i = 0; i < 3 * static_cast<int>(kMaxCachedBlocks); ++i) blocks.push_back(large_allocate(kHugePage * (1 + i % 3)));
  for (std::size_t i = 0; i < blocks.size(); ++i) large_deallocate(blocks[i], kHugePage * (1 + i % 3));
  EXPECT_LE(cache.cached_bytes(), kMaxCachedBytes);
  EXPECT_LE(cache.cached_bytes(), kMaxCachedBlocks * 4 * kHugePage);
  EXPECT_GT(cache.cached_bytes(), 0u);
  // Blocks below a huge page are bounded apart.
  release_cached_memory();
  blocks.clear();
  for (int i = 0; i < 48; ++i) blocks.push_back(large_allocate(std::size_t{1} << 20));
  for (void* p : blocks) large_deallocate(p, std::size_t{1} << 20);
  EXPECT_LE(cache.cached_bytes(), kMaxCachedSmallBytes);
  EXPECT_GT(cache.cached_bytes(), 0u);
  EXPECT_EQ(cached_memory_bytes(), cache.cached_bytes());
  release_cached_memory();
  EXPECT_EQ(cache.cached_bytes(), 0u);
  EXPECT_EQ(cached_memory_bytes(), 0u);
}
#endif

TEST(LargeAlloc, VectorsOnReusedBlocksStartValueInitialised) {
  const std::size_t n = (std::size_t{6} << 20) / sizeof(std::uint32_t);
  {
    LargeVector<std::uint32_t> dirty(n);
    std::memset(dirty.data(), 0xab, n * sizeof(std::uint32_t));
  }
  const LargeVector<std::uint32_t> fresh(n);  // likely the block just freed, marked MADV_FREE
  std::size_t nonzero = 0;
  for (std::uint32_t v : fresh) nonzero += v != 0;
  EXPECT_EQ(nonzero, 0u);
}

TEST(LargeAlloc, ThreadsAllocatingAndFreeingConcurrentlyKeepTheirBytes) {
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < 4; ++t)
    threads.emplace_back([t] {
      std::mt19937_64 rng(t + 1);
      std::uniform_int_distribution<std::size_t> size(1, std::size_t{5} << 20);
      for (int i = 0; i < 60; ++i) {
        const std::size_t n = size(rng);
        auto* p = static_cast<unsigned char*>(large_allocate(n));
        fill_and_check(p, n, static_cast<unsigned char>(t * 61 + i));
        large_deallocate(p, n);
      }
    });
  for (auto& th : threads) th.join();
}

}  // namespace
}  // namespace kerf::detail
