// The normal-incidence ring references of the real-data section (bench/real/README.md): what an
// isotropic model predicts for the held-out rows at theta_i = 0.
//
// At normal incidence an isotropic BRDF depends on theta_s alone: all rows of a ring of equal
// theta_s have one value, per channel. The azimuth-gap protocol hides part of every ring. Two
// references predict the hidden part of each ring by a mean, per channel:
//   - `training`: the mean of the ring's training rows. It is the value an isotropic model that
//     reproduces its training rows at theta_i = 0 as well as any can (in least squares, as `rel`
//     counts) predicts there; a fit that predicts the hidden part better does so by missing its
//     own training rows of that ring.
//   - `held_out`: the mean of the ring's held-out rows, the value that minimises the held-out
//     rows' squared error among all that an isotropic model can predict there: a floor, which
//     reads the held-out values (as the mirror floor does).
// Both count every held-out row at theta_i > 0 as exact (its measured value is its prediction),
// so they score the normal-incidence ring alone: where the floor misses a goal, no isotropic
// model meets it. A held-out row whose ring has no training row is a hole. References, never
// baselines.
#pragma once

#include <optional>
#include <vector>

#include "real/real_protocols.h"
#include "real/real_scoring.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

enum class RingMean { training, held_out };

/// The reference over `folds` (held-out rows of every fold scored once), or std::nullopt when no
/// held-out row lies at theta_i = 0.
std::optional<RealScore> normal_ring_reference(const BrdfTable& table, const std::vector<RealFold>& folds,
                                               RingMean source);

}  // namespace brdfmap::bench
