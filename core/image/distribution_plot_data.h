// The plot input of a distribution view: d and f on the view's grid as heat maps. Shared by
// `brdfmap plot` and the service's plot endpoints so both draw the same thing.
#pragma once

#include <string>

#include "image/plots.h"
#include "render/distribution_view.h"

namespace brdfmap {

/// f of `view` as the fitted map and, when the view has one, d (with its observed mask) as the
/// observed map, under `title`.
DistributionPlotData distribution_plot_data(const DistributionView& view, std::string title);

}  // namespace brdfmap
