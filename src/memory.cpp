// SPDX-License-Identifier: GPL-3.0-or-later
// kerf::ScratchMemory: the public switch of the block cache in large_alloc.h.

#include <kerf/memory.h>

#include "large_alloc.h"

namespace kerf {

ScratchMemory::ScratchMemory() {
  if (detail::BlockCache* c = detail::BlockCache::get()) c->enter();
}

ScratchMemory::~ScratchMemory() {
  if (detail::BlockCache* c = detail::BlockCache::get()) c->leave();
}

std::size_t ScratchMemory::kept_bytes() {
  const detail::BlockCache* c = detail::BlockCache::get();
  return c ? c->kept() : 0;
}

}  // namespace kerf
