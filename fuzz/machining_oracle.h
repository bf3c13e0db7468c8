// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The oracle for machinability findings shared by fab_fuzz and offset_checks_fuzz.

#include <kerf/machining.h>
#include <kerf/morphology.h>
#include <kerf/offset.h>

#include "fuzz_util.h"

#include <cmath>
#include <cstddef>
#include <vector>

namespace kerf::fuzz {

// A fragile finding is narrower than the minimum feature, lies on one of its piece's cuts
// (inside, or on the boundary for a neck thinner than the band; several cuts to a piece where an
// offset splits one) and names real curve stretches.
inline void check_fragile(const MachiningIssue& is, const std::vector<Cut>& cuts, double min_feature, std::size_t curve_count) {
  KERF_FUZZ_CHECK(is.width < min_feature && is.measured == is.width);
  bool on_one = false;
  for (const Cut& c : cuts) {
    if (c.piece != is.piece) continue;
    const Region r{c.outer, c.holes, c.area};
    on_one |= contains(r, is.at) || distance_to_boundary(r, is.at) <= 1e-9 * (1 + std::abs(is.at.x) + std::abs(is.at.y));
  }
  KERF_FUZZ_CHECK(on_one);
  for (const auto& s : is.curves) KERF_FUZZ_CHECK(s.curve < curve_count && s.t0 >= 0 && s.t0 <= 1 && s.t1 >= 0 && s.t1 <= 1);
}

}  // namespace kerf::fuzz
