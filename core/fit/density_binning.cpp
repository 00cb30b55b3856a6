#include "fit/density_binning.h"

#include <string>

namespace brdfmap {

namespace {

// Interior gaps up to 2 x 4 cells wide are closed before every EM (fill_interior_gaps).
constexpr int kGapRadius = 4;

/// True when the cells at or above half the peak of d span at most 2 cells along an axis
/// through the peak: the lobe is not resolved by the grid.
bool peak_is_unresolved(const ObservedDistribution& d) {
  Eigen::Index pi = 0, pj = 0;
  const double peak = d.value.maxCoeff(&pi, &pj);
  if (!(peak > 0.0)) return false;
  int along_a = 0, along_b = 0;
  for (Eigen::Index i = 0; i < d.value.rows(); ++i) along_a += d.value(i, pj) >= 0.5 * peak ? 1 : 0;
  for (Eigen::Index j = 0; j < d.value.cols(); ++j) along_b += d.value(pi, j) >= 0.5 * peak ? 1 : 0;
  return along_a <= 2 || along_b <= 2;
}

}  // namespace

std::vector<ObservedDistribution> bin_distributions(FitState& state) {
  std::vector<ObservedDistribution> distributions;
  const std::vector<PreparedSample>& samples = state.samples;
  for (int l = 0; l < state.lobe_count; ++l) {
    std::vector<int> cells(samples.size());
    std::vector<double> values(samples.size());
    const std::vector<double> inverse = state.model.lobes[l].inverse_factors(samples, state.directions);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      cells[i] = samples[i].cell;
      values[i] = state.density_estimate(samples[i], l, inverse[i]) * samples[i].value_factor;
    }
    ObservedDistribution d = bin_distribution(state.grid, cells, values);
    // Close the sampling pattern's interior gaps (cells between observed ones) by
    // interpolation, in every missing mode, so only the real hole is left to the model:
    // imputing them from the mixture would let its shape, not the data, fill them.
    // The elliptical profile is one smooth 1-D function: every gap between two observed
    // zeta cells is interior, however wide (UTIA's 15-degree steps leave wide ones near a
    // sharp peak), and a straight line across it is the smoothest guess.
    d = fill_interior_gaps(d, state.elliptical ? state.grid.a_count() : kGapRadius);
    distributions.push_back(std::move(d));
  }
  if (!state.resolution_noted && !state.elliptical) {
    for (const ObservedDistribution& d : distributions) {
      if (peak_is_unresolved(d)) {
        state.diag.notes.push_back("the observed lobe is at most 2 cells of d wide (resolution limit of "
                                   "the grid); raise the options theta_bins / phi_bins (--theta-bins / "
                                   "--phi-bins) or expect a wider lobe");
        state.resolution_noted = true;
        break;
      }
    }
  }
  return distributions;
}

}  // namespace brdfmap
