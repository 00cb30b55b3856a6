// The held-out protocols of the real-data section (bench/real/README.md) and the baselines
// that predict each protocol's held-out rows from the measured rows alone.
//
// Mini-Diff (rows with theta_s <= 75 deg; above it the instrument's software tapers to 0):
//   a     elevation: fit theta_s <= 60, predict 60 < theta_s <= 75. Baseline: the same
//         (theta_i, phi_s) row at theta_s = 60 ("clamp at 60").
//   b     incidence: fit theta_i <= 40, predict theta_i = 60. Baseline: the same
//         (theta_s, phi_s) row at theta_i = 40 ("nearest theta_i").
//   c     azimuth gap: hide 50 <= phi_s <= 130 (theta_s > 0), fit the rest. Baseline: linear in
//         phi_s between the rows at phi_s = 40 and 140 ("linear in phi").
// Cornell (scattered):
//   inc   incidence: fit theta_i <= 60, predict 70 and 80. Baseline: the nearest outgoing
//         direction (relative to phi_i) among the theta_i = 60 rows.
//   int   interior: hide theta_i 30 and 50. Baseline: the mean of the nearest outgoing samples
//         at the two neighbouring incidences.
//   cv    5-fold cross-validation over rows (seeded shuffle). Baseline: the nearest outgoing
//         sample at the same theta_i among the fold's training rows.
// RGL tensor files (one phi_i, whole theta_i slices; the padded 90 deg slice is missing):
//   rgl-int  interior: hide the theta_i slice nearest 40 deg. Baseline: the mean of the nearest
//            outgoing samples at the two neighbouring incidences.
//   rgl-inc  incidence: hide the slices above the second-largest measured theta_i (and above
//            60 deg). Baseline: the nearest outgoing sample at the highest kept incidence.
// All:
//   full  every kept row: the fit the isotropy, diffuse and amplitude checks look at.
// Every protocol also scores each fit on its own training rows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "real/real_files.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

struct RealProtocol {
  std::string key;            ///< "a", "b", "c", "inc", "int", "cv", "rgl-int", "rgl-inc", "full"
  std::string name;           ///< "elevation", ...
  std::string description;    ///< one line for the report
  std::string baseline_name;  ///< "clamp at 60", ...; empty for "full"
  Instrument instrument = Instrument::mini_diff;
};

/// Every protocol of both instruments, in report order.
const std::vector<RealProtocol>& real_protocols();

/// One fit of a protocol: the rows it is given, the rows it predicts, and the baseline's
/// prediction of each held-out row (std::nullopt where the baseline's row is not measured).
struct RealFold {
  std::vector<std::size_t> training;
  std::vector<std::size_t> held;
  std::vector<std::optional<Rgb>> baseline;
};

/// The kept rows of a table: observed, finite, and (Mini-Diff) theta_s <= 75 deg.
std::vector<std::size_t> kept_rows(const BrdfTable& table, Instrument instrument);

/// The folds of `protocol` on `kept` rows of `table` (one fold; five for "cv", shuffled with
/// `seed`).
std::vector<RealFold> split_protocol(const RealProtocol& protocol, const BrdfTable& table,
                                     const std::vector<std::size_t>& kept, std::uint64_t seed);

/// The table a fit of `fold` receives: `table` with every row that is not a training row
/// marked missing (values NaN), so a gridded table keeps its grid.
BrdfTable training_table(const BrdfTable& table, const std::vector<std::size_t>& training);

}  // namespace brdfmap::bench
