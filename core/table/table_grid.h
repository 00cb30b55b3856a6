// Recognising a regular 4-D grid in a list of samples (for text formats that store rows in
// any order), and laying the samples out in RegularGrid order.
#pragma once

#include <optional>
#include <vector>

#include "table/brdf_table.h"

namespace brdfmap {

/// The regular grid spanned by the samples' distinct angle values, if the samples lie on it:
/// every sample's (theta_i, phi_i, theta_o, phi_o) is a grid node (exact comparison), no node
/// appears twice, and at least half of the nodes are present (so a handful of scattered
/// directions is not mistaken for a sparse grid). std::nullopt otherwise.
std::optional<RegularGrid> find_regular_grid(const std::vector<BrdfSample>& samples);

/// Reorders table.samples into the order of `grid` (RegularGrid) and sets table.grid. Nodes
/// with no sample become missing samples (NaN values) at the node's directions. Every sample
/// must be a node of the grid (find_regular_grid guarantees it); throws InvalidArgument
/// otherwise.
void arrange_on_grid(BrdfTable& table, const RegularGrid& grid);

/// find_regular_grid + arrange_on_grid; returns whether the table is now gridded.
bool grid_if_regular(BrdfTable& table);

/// The regular grid of the UTIA database: theta 0..75 deg step 15, phi 0..352.5 deg step 7.5.
RegularGrid utia_grid();

/// True when `grid` has the UTIA axes (within 1e-9 rad per value).
bool is_utia_grid(const RegularGrid& grid);

}  // namespace brdfmap
