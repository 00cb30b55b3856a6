// Step 1 of the fit pipeline (fitter.cpp): the observed samples above the horizon with their fixed
// geometry (prepared_sample.h), and their cells on the grid of d.
#pragma once

#include <vector>

#include "fit/observed_distribution.h"
#include "fit/prepared_sample.h"
#include "fit/sample_directions.h"
#include "table/brdf_table.h"

namespace brdfmap {

struct PreparedSamples {
  std::vector<PreparedSample> samples;
  /// phi_i of the samples with theta_i > 0 (phi_i is meaningless at normal incidence).
  std::vector<double> incidence_azimuths;
};

/// The observed samples with finite values whose directions are both above the horizon.
PreparedSamples prepare_samples(const BrdfTable& table);

/// Sets each sample's cell of `grid` and its p -> grid value factor; with `half_vectors` (the
/// samples' distinct h, sample_directions.h) once per distinct half vector.
void place_samples(const DistributionGrid& grid, std::vector<PreparedSample>& samples,
                   const DistinctDirections* half_vectors = nullptr);

}  // namespace brdfmap
