// Every density form has every part a form needs (docs/architecture.md, "Adding a density
// form"): a name that round-trips, a grid of d whose cells hold its half vectors, one p(h)
// (evaluate and evaluate_fast agree), a lobe with K > 0 at the specular peak, a fit, and a
// BRDF Explorer shader. The switch in `listed` has no default: with -Wswitch (on under
// BRDFMAP_WERROR) a new enumerator does not compile until it is listed here.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "export/brdf_explorer_writer.h"
#include "fit/fit_options.h"
#include "fit/fitter.h"
#include "fit/observed_distribution.h"
#include "model/fitted_brdf.h"
#include "model/lobe.h"
#include "synth/analytic_brdfs.h"
#include "fit_test_support.h"

using namespace brdfmap;

namespace {

/// The forms; a new enumerator must be added to the switch (and so to this list).
bool listed(DensityForm form) {
  switch (form) {
    case DensityForm::separable:
    case DensityForm::slope_space:
    case DensityForm::projected_disk:
    case DensityForm::elliptical:
      return true;
  }
  return false;
}

const std::vector<DensityForm> kForms{DensityForm::separable, DensityForm::slope_space, DensityForm::projected_disk,
                                      DensityForm::elliptical};

/// The grid of d for a form as the fitter makes it (fitter.cpp, lobe_orientation.cpp).
DistributionGrid grid_of(DensityForm form) {
  if (form == DensityForm::separable) return make_separable_grid(16, 16, kTwoPi);
  if (form == DensityForm::elliptical) return make_elliptical_grid(32, 0.3, 0.2, 0.1);
  return make_rotated_grid(form, 16, 16, 0.3);
}

}  // namespace

TEST_CASE("density forms: every form has a name, a grid, one p(h), a lobe, a fit and a shader",
          "[fit][density]") {
  const BrdfTable table = test::utia_without_grazing(AnisotropicGgx(test::copper(0.3, 0.15, 20.0)));
  for (const DensityForm form : kForms) {
    INFO(to_string(form));
    REQUIRE(listed(form));
    CHECK(parse_enum<DensityForm>(to_string(form)) == form);
    const DistributionGrid grid = grid_of(form);
    CHECK(grid.form == form);
    const Vec3 h = direction_from_spherical(0.2, 0.7);
    CHECK(grid.locate(h) >= 0);
    CHECK(std::isfinite(grid.value_factor(h)));
    CHECK(grid.value_factor(h) > 0.0);
    FitOptions options;
    options.density_form = form;
    options.quality = Quality::draft;
    const FitResult fit = fit_brdf(table, options);
    REQUIRE(fit.diagnostics.status != FitStatus::failed);
    REQUIRE(fit.parameters.lobes[0].form == form);
    const FittedBrdf brdf(fit.parameters);
    const Lobe& lobe = brdf.lobe(0);
    CHECK(lobe.has_mass());
    const Vec3 k1 = direction_from_spherical(0.5, 0.0);
    const Vec3 k2 = direction_from_spherical(0.5, kPi);  // the mirror direction: h = n
    const Vec3 n{0.0, 0.0, 1.0};
    const double p = lobe.density().evaluate(n);
    CHECK(p > 0.0);
    CHECK(lobe.density().evaluate_fast(n) == Approx(p).epsilon(1e-4));
    const double g1 = lobe.shadowing().g(k1), g2 = lobe.shadowing().g(k2);
    const double k = Lobe::factor(p, lobe.direction_factor(g1), g2);
    // K and its inverse are one factor.
    CHECK(Lobe::factor_from_inverse(p, lobe.inverse_factor(g1, g2)) == Approx(k).epsilon(1e-14));
    CHECK(brdf.specular(k1, k2)[0] > 0.0);
    CHECK_FALSE(brdf_explorer_document(brdf, "test").empty());
  }
}
