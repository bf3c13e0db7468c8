// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Keeping kerf's scratch memory between calls, for callers that build again and again.

#include <cstddef>

namespace kerf {

/// While an object of this class lives on a thread, kerf keeps the large scratch blocks (256 KiB
/// and more: the planar map's arrays, the grids behind snapping, validation and the checks, and
/// the 2 MiB chunks of each call's arena, from which a call's blocks of 16 KiB up to 1 MiB come)
/// that its work on that thread frees, up to 256 MiB, and reuses them for the next arrays of about
/// the same size; blocks not reused within the next 256 large allocations are freed. When the last
/// object on the thread ends, every kept block is freed. Without one each call's scratch goes
/// back to the allocator when the call returns, but for up to two 2 MiB chunks of the calls'
/// arenas (4 MiB in the whole process), kept for the next call on any thread. Make and destroy it on the
/// same thread (as a local variable); objects nest.
///
/// For an editor rebuilding the map on every edit, a benchmark, a fuzzer: the memory a build
/// freed is already backed, so the next build neither faults it in nor zeroes it afresh. Where a
/// page fault is dear (virtual machines whose freed memory goes back to the host: ~16 µs a 4 KiB
/// page on this project's) that was most of a build's time; since kerf's blocks of 1 MiB and more
/// are huge-page mappings the gain is smaller: the 115-piece jigsaw's planar map takes ~10 ms a
/// build in a loop without one, ~6 ms with one (docs/memory.md).
class ScratchMemory {
 public:
  ScratchMemory();
  ~ScratchMemory();
  ScratchMemory(const ScratchMemory&) = delete;
  ScratchMemory& operator=(const ScratchMemory&) = delete;

  /// Bytes kept on the calling thread now.
  static std::size_t kept_bytes();
};

}  // namespace kerf
