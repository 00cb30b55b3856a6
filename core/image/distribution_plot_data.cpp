#include "image/distribution_plot_data.h"

#include <utility>

namespace brdfmap {

DistributionPlotData distribution_plot_data(const DistributionView& view, std::string title) {
  DistributionPlotData data;
  data.fitted.theta_h = view.theta_h;
  data.fitted.phi_h = view.phi_h;
  data.fitted.values = view.fitted;
  if (!view.observed.empty()) {
    data.observed.theta_h = view.theta_h;
    data.observed.phi_h = view.phi_h;
    data.observed.values = view.observed;
    data.observed.observed = view.observed_mask;
  }
  data.title = std::move(title);
  return data;
}

}  // namespace brdfmap
