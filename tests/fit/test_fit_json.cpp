// fit.json round trip and strictness; FitOptions from string pairs.
#include <catch2/catch.hpp>

#include <string>

#include "fit_test_support.h"
#include "json/fit_json.h"
#include "math/errors.h"

using namespace brdfmap;

namespace {

FitResult sample_result() {
  FitResult r;
  r.parameters = test::disk_model_parameters();
  r.options = resolve_quality_preset(FitOptions{});
  r.diagnostics.status = FitStatus::iteration_cap;
  r.diagnostics.reason = "cap";
  r.diagnostics.outer_iterations = 4;
  r.diagnostics.inner_iterations = 321;
  r.diagnostics.objective_trace = {-3.0, -2.5, -2.25};
  r.diagnostics.timings_seconds = {{"em", 0.125}, {"total", 0.5}};
  r.diagnostics.notes = {"a note"};
  r.diagnostics.observed_samples = 62208;
  r.diagnostics.missing_samples = 20736;
  return r;
}

std::string format_error_of(const nlohmann::json& document) {
  try {
    fit_result_from_json(document);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("fit.json round-trips every field", "[json]") {
  const FitResult original = sample_result();
  const nlohmann::json document = fit_result_to_json(original);
  CHECK(document.at("schema") == kFitSchema);
  const FitResult back = fit_result_from_json(nlohmann::json::parse(document.dump()));
  CHECK(back.parameters.rho_d == original.parameters.rho_d);
  CHECK(back.parameters.fresnel_r0 == original.parameters.fresnel_r0);
  REQUIRE(back.parameters.lobes.size() == 1);
  CHECK(back.parameters.lobes[0].form == DensityForm::projected_disk);
  CHECK(back.parameters.lobes[0].u.weights == original.parameters.lobes[0].u.weights);
  CHECK(back.parameters.lobes[0].v.spacing == original.parameters.lobes[0].v.spacing);
  CHECK(back.parameters.lobes[0].phi0 == original.parameters.lobes[0].phi0);
  CHECK(back.options.m_components == original.options.m_components);
  CHECK(back.options.phi_period == Approx(original.options.phi_period));
  CHECK(back.options.missing_mode == original.options.missing_mode);
  CHECK(back.diagnostics.status == FitStatus::iteration_cap);
  CHECK(back.diagnostics.objective_trace == original.diagnostics.objective_trace);
  CHECK(back.diagnostics.timings_seconds == original.diagnostics.timings_seconds);
  CHECK(back.diagnostics.notes == original.diagnostics.notes);
  CHECK(back.diagnostics.missing_samples == 20736);
}

TEST_CASE("fit.json reader is strict and names the field", "[json]") {
  const nlohmann::json good = fit_result_to_json(sample_result());
  nlohmann::json bad = good;
  bad["schema"] = "brdfmap.fit/0";
  CHECK(format_error_of(bad).find("schema") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][0]["u"]["weights"][2] = "x";
  CHECK(format_error_of(bad).find("parameters.lobes[0].u.weights[2]") != std::string::npos);
  bad = good;
  bad["parameters"]["rho_d"] = {0.1, 0.2};
  CHECK(format_error_of(bad).find("parameters.rho_d") != std::string::npos);
  bad = good;
  bad["options"]["M"] = 1.5;
  CHECK(format_error_of(bad).find("options.M") != std::string::npos);
  bad = good;
  bad["options"]["colour"] = "red";
  CHECK(format_error_of(bad).find("options.colour") != std::string::npos);
  bad = good;
  bad["diagnostics"]["status"] = "fine";
  CHECK(format_error_of(bad).find("diagnostics.status") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][0].erase("phi0");
  CHECK(format_error_of(bad).find("parameters.lobes[0].phi0") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][0]["v"]["spacing"] = -1.0;
  CHECK(format_error_of(bad).find("parameters.lobes[0].v.spacing") != std::string::npos);
  CHECK_THROWS_AS(fit_result_from_json(nlohmann::json::array()), FormatError);
}

TEST_CASE("fit options from strings: known keys parse, unknown keys are named", "[json][options]") {
  const FitOptions o = fit_options_from_strings({{"M", "20"},
                                                 {"N", "12"},
                                                 {"missing", "prior"},
                                                 {"prior_weight", "0.2"},
                                                 {"rs", "metal"},
                                                 {"quality", "draft"},
                                                 {"density", "separable"},
                                                 {"phi_period", "180"},
                                                 {"per_channel", "true"}});
  CHECK(o.m_components == 20);
  CHECK(o.n_components == 12);
  CHECK(o.missing_mode == MissingMode::prior);
  CHECK(o.prior_weight == 0.2);
  CHECK(o.fresnel_range == FresnelRange::metal);
  CHECK(o.quality == Quality::draft);
  CHECK(o.density_form == DensityForm::separable);
  CHECK(o.phi_period == Approx(kPi));
  CHECK(o.per_channel_lobe);
  try {
    fit_options_from_strings({{"M", "16"}, {"colour", "red"}});
    FAIL("unknown key accepted");
  } catch (const InvalidArgument& e) {
    CHECK(std::string(e.what()).find("colour") != std::string::npos);
  }
  CHECK_THROWS_AS(fit_options_from_strings({{"M", "sixteen"}}), InvalidArgument);
  CHECK_THROWS_AS(fit_options_from_strings({{"M", "-3"}}), InvalidArgument);
  CHECK_THROWS_AS(fit_options_from_strings({{"phi_period", "100"}}), InvalidArgument);
  CHECK_THROWS_AS(fit_options_from_strings({{"missing", "zeros"}}), InvalidArgument);
  // Round trip through strings.
  const FitOptions again = fit_options_from_strings(fit_options_to_strings(o));
  CHECK(again.m_components == o.m_components);
  CHECK(again.phi_period == Approx(o.phi_period));
  CHECK(again.per_channel_lobe == o.per_channel_lobe);
}

TEST_CASE("option validation and names", "[options]") {
  FitOptions o;
  o.prior_weight = -1.0;
  CHECK_THROWS_AS(o.validate(), InvalidArgument);
  o = FitOptions{};
  o.theta_bins = 3;
  CHECK_THROWS_AS(o.validate(), InvalidArgument);
  const FitOptions resolved = resolve_quality_preset(FitOptions{});
  CHECK(resolved.m_components > 0);
  CHECK(resolved.theta_bins > 0);
  CHECK(resolved.tolerance > 0.0);
  for (MissingMode m : {MissingMode::prior, MissingMode::em, MissingMode::both}) {
    CHECK(parse_missing_mode(to_string(m)) == m);
  }
  for (DensityForm f : {DensityForm::separable, DensityForm::slope_space, DensityForm::projected_disk}) {
    CHECK(parse_density_form(to_string(f)) == f);
  }
  for (FresnelRange r : {FresnelRange::metal, FresnelRange::dielectric, FresnelRange::automatic}) {
    CHECK(parse_fresnel_range(to_string(r)) == r);
  }
  for (Quality q : {Quality::draft, Quality::standard, Quality::high}) CHECK(parse_quality(to_string(q)) == q);
  CHECK_THROWS_AS(parse_quality("best"), InvalidArgument);
}
