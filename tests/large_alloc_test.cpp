// SPDX-License-Identifier: GPL-3.0-or-later
// The allocator of kerf's large scratch arrays (src/large_alloc.h): every block holds its bytes,
// and the huge-page advice covers exactly the whole 2 MiB pages inside a block.
#include "large_alloc.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace kerf::detail
