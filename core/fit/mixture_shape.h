// The mixture shape (shape_stage.h): the density's mixtures fitted to the binned d by MAP-EM
// (em_fitter.h, docs/method.md section 2.3), warm-started from the previous outer iteration.
#pragma once

#include "fit/shape_stage.h"

namespace brdfmap {

class MixtureShape : public ShapeStage {
 public:
  /// `warm`: the first iteration continues from the candidate's EM state instead of a fresh
  /// start (the rest of the mixture's budget under profile auto).
  explicit MixtureShape(bool warm) : warm_(warm) {}
  ProfileShape shape() const override { return ProfileShape::mixture; }
  std::optional<std::string> fit_lobe(FitState& state, int l, int outer, int max_outer,
                                      const std::vector<ObservedDistribution>& distributions,
                                      bool& any_signal) override;

 private:
  bool warm_;
};

}  // namespace brdfmap
