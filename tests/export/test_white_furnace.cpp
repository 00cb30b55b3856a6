#include <catch2/catch.hpp>

#include <vector>

#include "export/fit_export.h"
#include "export_test_support.h"
#include "sampling/directional_albedo.h"

using namespace brdfmap;

namespace {

/// A perfect reflector's facets: F = 1 at every angle, no diffuse term.
FitParameters white_lobe(double alpha_x, double alpha_y) {
  FitParameters parameters = test::model_with(test::elliptical_lobe(alpha_x, alpha_y, 0.2),
                                              {0.0, 0.0, 0.0}, {1.0, 1.0, 1.0});
  parameters.fresnel_rise = {0.0, 0.0, 0.0};
  return parameters;
}

}  // namespace

TEST_CASE("white furnace: a bounded amplitude never reflects more than it receives", "[sampling]") {
  AlbedoOptions options;
  options.theta_count = 16;
  options.azimuths = 4;
  std::vector<double> at_normal;
  for (const auto& [alpha_x, alpha_y] : {std::pair{0.05, 0.05}, {0.3, 0.1}, {0.7, 0.7}}) {
    const FittedBrdf brdf(white_lobe(alpha_x, alpha_y));
    REQUIRE(amplitude_bounded(brdf.parameters()));
    const auto rows = directional_albedo(brdf, options);
    INFO("alpha " << alpha_x << ", " << alpha_y);
    CHECK(largest_specular_albedo(rows) <= 1.0 + 2e-3);
    at_normal.push_back(rows.front().specular[0]);
  }
  // Single scattering loses what masking hides and what facets reflect below the horizon:
  // little for a smooth lobe, much for a rough one.
  CHECK(at_normal[0] > 0.97);
  CHECK(at_normal[1] < at_normal[0]);
  CHECK(at_normal[2] < at_normal[1]);
}

TEST_CASE("white furnace: an unbounded amplitude is reported, not hidden", "[sampling]") {
  FitParameters parameters = white_lobe(0.2, 0.2);
  parameters.fresnel_r0 = {1.6, 1.6, 1.6};
  const FittedBrdf brdf(parameters);
  CHECK_FALSE(amplitude_bounded(parameters));
  const ExportOutput out = export_fit(brdf, ExportTarget::albedo, "fit.json");
  REQUIRE(out.notes.size() == 2);
  CHECK(out.notes[1].find("not bounded") != std::string::npos);
  CHECK(out.notes[1].find("reflects more than it receives") != std::string::npos);
  CHECK(out.bytes.find("theta_i_deg,E_r,E_g,E_b,specular_r,specular_g,specular_b\n") != std::string::npos);
}
