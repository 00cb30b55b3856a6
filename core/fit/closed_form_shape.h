// The closed-form shape (shape_stage.h): the elliptical form's Student-t profile fitted to the
// samples themselves with rho_d and the amplitude (closed_form_fit.h), the axes' ratio and
// angle refined from the second iteration on.
#pragma once

#include <vector>

#include "fit/shape_stage.h"

namespace brdfmap {

class ClosedFormShape : public ShapeStage {
 public:
  ProfileShape shape() const override { return ProfileShape::student_t; }
  std::optional<std::string> fit_lobe(FitState& state, int l, int outer, int max_outer,
                                      const std::vector<ObservedDistribution>& distributions,
                                      bool& any_signal) override;

 private:
  std::vector<ClosedFormSample> points_;  ///< reused: its capacity stays across iterations
};

}  // namespace brdfmap
