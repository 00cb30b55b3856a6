// The mirror floor of the real-data section (bench/real/README.md): the least error a
// mirror-symmetric model can reach on the rows of a table with one phi_i.
//
// A reciprocal, isotropic (or plane-symmetric) BRDF gives the same value at the outgoing
// direction (theta_s, phi_s) and at its mirror image across the plane of incidence,
// (theta_s, 2 phi_i - phi_s), for the same incidence. Measured mirror pairs differ (noise, a
// tilted sample, an asymmetric instrument); a model that respects the symmetry predicts one value
// f for both rows of a pair, and the f that minimises the pair's summed squared log error,
// (ln(f + eps) - ln(m + eps))^2 + (ln(f + eps) - ln(m' + eps))^2, is the geometric mean
//   f = sqrt((m + eps) (m' + eps)) - eps      (eps = kLogOffset, m and m' clamped at 0).
// Scored with the section's log and rel on a protocol's rows, that prediction is the floor: it
// reads the held-out values themselves, so it is a reference, never a baseline.
//
// The partner of a row is another observed, kept row at the same incidence direction whose
// outgoing direction lies within kMirrorToleranceDeg of the mirror image. Rows in the plane of
// incidence (phi_s = phi_i or phi_i + 180 deg, theta_s = 0) are their own mirror image: no
// symmetry constrains them, so they have no partner, like rows whose mirror image is not
// measured; the floor leaves them out (its holes).
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "real/real_scoring.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// How close (degrees, as the angle between two directions) a row must be to a mirror image or
/// an incidence to match it. The development grids step by 1 deg in theta_s and 10 deg in
/// phi_s (0.17 deg apart at theta_s = 1 deg); their angles are written with 6 or more digits.
constexpr double kMirrorToleranceDeg = 0.05;

/// Whether every row of `rows` has the same phi_i within kMirrorToleranceDeg (normal incidence,
/// where phi_i names no direction, included). The floor is defined on such tables only.
bool single_incidence_azimuth(const BrdfTable& table, const std::vector<std::size_t>& rows);

/// For each row of `rows`, its mirror partner among `measured` (indices into table.samples):
/// the nearest row other than itself at the row's incidence direction whose outgoing direction
/// lies within kMirrorToleranceDeg of (theta_s, 2 phi_i - phi_s); std::nullopt where there is
/// none.
std::vector<std::optional<std::size_t>> mirror_partners(const BrdfTable& table,
                                                        const std::vector<std::size_t>& rows,
                                                        const std::vector<std::size_t>& measured);

/// The floor's prediction of a row from its measurement and its partner's: per channel
/// sqrt((m + eps)(m' + eps)) - eps, m and m' clamped at 0 as the scores clamp them.
Rgb mirror_floor_value(const Rgb& measured, const Rgb& partner);

/// The floor's predictions of `rows` (std::nullopt where a row has no partner among
/// `measured`), for add_rows().
std::vector<std::optional<Rgb>> mirror_floor_predictions(const BrdfTable& table,
                                                         const std::vector<std::size_t>& rows,
                                                         const std::vector<std::size_t>& measured);

/// The floor scored on `rows`: log and rel of mirror_floor_predictions(), rows without a
/// partner counted as holes. std::nullopt when the table has more than one phi_i.
std::optional<RealScore> mirror_floor_score(const BrdfTable& table,
                                            const std::vector<std::size_t>& rows,
                                            const std::vector<std::size_t>& measured);

}  // namespace brdfmap::bench
