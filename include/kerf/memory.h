// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file memory.h
/// kerf's cache of large scratch blocks. Stages that need arrays of a megabyte or more (the
/// planar map, the spatial grids, validation) take them as whole mappings on 2 MiB transparent
/// huge pages and, when done, keep up to 16 of them (512 MiB at most) for the next stage or the
/// next build, marked MADV_FREE so that the kernel can reclaim them under memory pressure.
/// On a VM where a page fault costs ~15 µs this halves a one-shot `kerf fab` of a large
/// drawing's page faults (docs/memory.md). Linux only; elsewhere, and under the sanitizers,
/// blocks come from operator new and the cache stays empty.

#include <cstddef>

namespace kerf {

/// Bytes held in the cache of freed large blocks (not counting blocks in use). Thread-safe.
std::size_t cached_memory_bytes();

/// Returns every cached block to the operating system now. Thread-safe; blocks in use are
/// unaffected. For long-running hosts that want their resident size back after a big job.
void release_cached_memory();

}  // namespace kerf
