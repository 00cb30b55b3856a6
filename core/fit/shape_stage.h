// Stage 3 of the outer loop (fitter.cpp): the lobe's shape, fitted per lobe by one of two
// implementations behind this interface: the semi-parametric mixture by MAP-EM on the binned d
// (mixture_shape.h) or the elliptical form's closed-form profile on the samples themselves
// (closed_form_shape.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fit/fit_state.h"

namespace brdfmap {

class ShapeStage {
 public:
  virtual ~ShapeStage() = default;
  /// The profile the stage fits.
  virtual ProfileShape shape() const = 0;
  /// Fits lobe `l` in outer iteration `outer` of `max_outer` and stores it in
  /// FitState::model.params.lobes[l]; `distributions` is the binned d of every lobe (empty when
  /// the stage does not read d). Sets `any_signal` when the lobe has a specular part. Returns
  /// why it failed, or nothing.
  virtual std::optional<std::string> fit_lobe(FitState& state, int l, int outer, int max_outer,
                                              const std::vector<ObservedDistribution>& distributions,
                                              bool& any_signal) = 0;
};

/// The density of an EM state on its grid (DensityParameters of the grid's form and axes).
DensityParameters density_on_grid(const EmState& em_state, const DistributionGrid& grid);

}  // namespace brdfmap
