// fit.json round trip and strictness; FitOptions from string pairs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "fit_test_support.h"
#include "fit/fit_option_table.h"
#include "json/fit_json.h"
#include "math/conventions.h"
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

/// A result with every field added after the first layout set to a non-default value.
FitResult extended_result() {
  FitResult r = sample_result();
  r.parameters.fresnel_r0 = {0.03, 0.05, 0.07};
  r.parameters.fresnel_rise = {0.5, 0.25, 1.5};
  r.parameters.fresnel_exponent = kLinearRiseExponent;
  r.options.rise_exponent = RiseExponent::linear;
  DensityParameters lobe = r.parameters.lobes[0];
  lobe.form = DensityForm::elliptical;
  lobe.alpha_x = 0.3;
  lobe.alpha_y = 0.125;
  r.parameters.lobes = {lobe, lobe, lobe};
  r.parameters.lobes[2].alpha_y = 0.0625;
  r.parameters.lobes[1].profile = ProfileShape::student_t;
  r.parameters.lobes[1].profile_beta = 1.25;
  r.parameters.lobes[1].profile_nu = 3.5;
  r.options.amplitude = AmplitudeMode::bounded;
  r.options.profile = ProfileMode::student_t;
  r.diagnostics.profile_reason = "student-t: requested";
  r.diagnostics.amplitude_reason = "shared rise";
  r.diagnostics.tail_reason = "GGX (nu = 1): requested";
  r.options.tail_index = TailIndex::ggx;
  r.options.isotropy = Isotropy::isotropic;
  r.options.per_channel_lobe = true;
  r.diagnostics.isotropic = true;
  r.diagnostics.isotropy_reason = "one phi_i";
  r.diagnostics.amplitude_exceeds_bound = true;
  r.options.noise_weighting = NoiseWeighting::off;
  r.diagnostics.noise.estimated = true;
  r.diagnostics.noise.weighted = true;
  r.diagnostics.noise.additive_sigma = 0.003;
  r.diagnostics.noise.relative_sigma = 0.0201;
  FitQuality& q = r.diagnostics.quality;
  q.assessed = true;
  q.samples = 60000;
  q.channels[0] = {0.031, 0.0041};
  q.channels[1] = {0.029, 0.0040};
  q.channels[2] = {0.035, 0.0043};
  q.rel_rms_cos = 0.032;
  q.log_rms = 0.0042;
  q.worst_region.theta_i_min_deg = 30.0;
  q.worst_region.theta_i_max_deg = 45.0;
  q.worst_region.theta_o_min_deg = 60.0;
  q.worst_region.theta_o_max_deg = 75.0;
  q.worst_region.share = 0.41;
  q.worst_region.rel_rms_cos = 0.12;
  q.worst_region.samples = 1152;
  q.last_relative_change = 3.5e-4;
  q.still_moving = true;
  return r;
}

/// fit_result_to_json(result) without the fields added after the first layout: what older
/// versions wrote.
nlohmann::json first_layout(const FitResult& result) {
  nlohmann::json document = fit_result_to_json(result);
  document["parameters"].erase("fresnel_rise");
  document["parameters"].erase("fresnel_exponent");
  document["parameters"].erase("body");
  for (auto& lobe : document["parameters"]["lobes"]) {
    lobe.erase("alpha_x");
    lobe.erase("alpha_y");
    lobe.erase("profile");
    lobe.erase("profile_beta");
    lobe.erase("profile_nu");
  }
  document["options"].erase("amplitude");
  document["options"].erase("rise_exponent");
  document["options"].erase("isotropy");
  document["options"].erase("profile");
  document["options"].erase("tail_index");
  document["options"].erase("noise_weighting");
  document["options"].erase("log_ratio_stage");
  document["options"].erase("body");
  for (const char* key : {"isotropic", "isotropy_reason", "profile_reason", "tail_reason", "amplitude_reason",
                          "amplitude_exceeds_bound", "noise", "quality", "log_ratio", "verdict"}) {
    document["diagnostics"].erase(key);
  }
  return document;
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

TEST_CASE("fit.json round-trips the amplitude, elliptical lobes, isotropy and quality",
          "[json]") {
  const FitResult original = extended_result();
  const nlohmann::json document = fit_result_to_json(original);
  CHECK(document.at("options").at("amplitude") == "bounded");
  CHECK(document.at("options").at("isotropy") == "isotropic");
  CHECK(document.at("parameters").at("lobes").at(0).at("form") == "elliptical");
  CHECK(document.at("diagnostics").at("quality").at("channels").at("g").at("rel_rms_cos") == 0.029);
  CHECK(document.at("diagnostics").at("quality").at("worst_region").at("theta_o_min_deg") == 60.0);
  const FitResult back = fit_result_from_json(nlohmann::json::parse(document.dump()));
  CHECK(back.parameters.fresnel_r0 == original.parameters.fresnel_r0);
  CHECK(back.parameters.fresnel_rise == original.parameters.fresnel_rise);
  CHECK(back.parameters.fresnel_exponent == kLinearRiseExponent);
  CHECK(back.options.rise_exponent == RiseExponent::linear);
  CHECK(document.at("options").at("rise_exponent") == "1");
  REQUIRE(back.parameters.lobes.size() == 3);
  for (std::size_t l = 0; l < 3; ++l) {
    CHECK(back.parameters.lobes[l].form == DensityForm::elliptical);
    CHECK(back.parameters.lobes[l].alpha_x == original.parameters.lobes[l].alpha_x);
    CHECK(back.parameters.lobes[l].alpha_y == original.parameters.lobes[l].alpha_y);
    CHECK(back.parameters.lobes[l].profile == original.parameters.lobes[l].profile);
    CHECK(back.parameters.lobes[l].profile_beta == original.parameters.lobes[l].profile_beta);
    CHECK(back.parameters.lobes[l].profile_nu == original.parameters.lobes[l].profile_nu);
  }
  CHECK(document.at("parameters").at("lobes").at(1).at("profile") == "student-t");
  CHECK(back.options.profile == ProfileMode::student_t);
  CHECK(back.diagnostics.profile_reason == "student-t: requested");
  CHECK(back.diagnostics.amplitude_reason == "shared rise");
  CHECK(back.diagnostics.tail_reason == "GGX (nu = 1): requested");
  CHECK(back.options.tail_index == TailIndex::ggx);
  CHECK(back.options.noise_weighting == NoiseWeighting::off);
  CHECK(back.diagnostics.noise.estimated);
  CHECK(back.diagnostics.noise.weighted);
  CHECK(back.diagnostics.noise.additive_sigma == 0.003);
  CHECK(back.diagnostics.noise.relative_sigma == 0.0201);
  CHECK(back.options.amplitude == AmplitudeMode::bounded);
  CHECK(back.options.isotropy == Isotropy::isotropic);
  CHECK(back.options.density_form == original.options.density_form);
  const FitDiagnostics& d = back.diagnostics;
  CHECK(d.isotropic);
  CHECK(d.isotropy_reason == "one phi_i");
  CHECK(d.amplitude_exceeds_bound);
  const FitQuality& q = d.quality;
  const FitQuality& o = original.diagnostics.quality;
  CHECK(q.assessed);
  CHECK(q.samples == o.samples);
  for (int c = 0; c < 3; ++c) {
    CHECK(q.channels[c].rel_rms_cos == o.channels[c].rel_rms_cos);
    CHECK(q.channels[c].log_rms == o.channels[c].log_rms);
  }
  CHECK(q.rel_rms_cos == o.rel_rms_cos);
  CHECK(q.log_rms == o.log_rms);
  CHECK(q.worst_region.theta_i_min_deg == 30.0);
  CHECK(q.worst_region.theta_i_max_deg == 45.0);
  CHECK(q.worst_region.theta_o_min_deg == 60.0);
  CHECK(q.worst_region.theta_o_max_deg == 75.0);
  CHECK(q.worst_region.share == o.worst_region.share);
  CHECK(q.worst_region.rel_rms_cos == o.worst_region.rel_rms_cos);
  CHECK(q.worst_region.samples == 1152);
  CHECK(q.last_relative_change == o.last_relative_change);
  CHECK(q.still_moving);
  // Written again, the document is the same.
  CHECK(fit_result_to_json(back) == document);
}

TEST_CASE("fit.json of the first layout (older versions) still reads", "[json]") {
  const FitResult original = extended_result();
  const FitResult back = fit_result_from_json(first_layout(original));
  // Schlick's form: rise = 1 - R_s per channel.
  CHECK(back.parameters.fresnel_r0 == original.parameters.fresnel_r0);
  for (int c = 0; c < 3; ++c) {
    CHECK(back.parameters.fresnel_rise[c] == 1.0 - original.parameters.fresnel_r0[c]);
  }
  CHECK(back.parameters.fresnel_exponent == kSchlickRiseExponent);
  CHECK(back.options.rise_exponent == RiseExponent::schlick);
  for (const DensityParameters& lobe : back.parameters.lobes) {
    CHECK(lobe.alpha_x == 1.0);
    CHECK(lobe.alpha_y == 1.0);
    CHECK(lobe.profile == ProfileShape::mixture);
  }
  CHECK(back.options.amplitude == AmplitudeMode::schlick);
  CHECK(back.options.profile == ProfileMode::mixture);
  CHECK(back.diagnostics.profile_reason.empty());
  CHECK(back.diagnostics.amplitude_reason.empty());
  CHECK(back.diagnostics.tail_reason.empty());
  // Written before the GGX refinement: those versions kept the closed form's own nu.
  CHECK(back.options.tail_index == TailIndex::free);
  // Written before the noise weighting: those versions weighted by cos^2 theta_i alone.
  CHECK(back.options.noise_weighting == NoiseWeighting::off);
  CHECK_FALSE(back.diagnostics.noise.estimated);
  CHECK_FALSE(back.diagnostics.noise.weighted);
  CHECK(back.options.isotropy == Isotropy::anisotropic);
  // Written before the log-ratio stage and the body reflection: Lambert's body, no stage.
  CHECK(back.parameters.body.kind == BodyKind::lambert);
  CHECK(back.options.log_ratio_stage == LogRatioStage::off);
  CHECK(back.options.body == BodyChoice::lambert);
  CHECK_FALSE(back.diagnostics.log_ratio.ran);
  CHECK(back.diagnostics.verdict.line.empty());
  CHECK_FALSE(back.diagnostics.isotropic);
  CHECK(back.diagnostics.isotropy_reason.empty());
  CHECK_FALSE(back.diagnostics.amplitude_exceeds_bound);
  CHECK_FALSE(back.diagnostics.quality.assessed);
  CHECK(back.diagnostics.quality.samples == 0);
  CHECK(back.diagnostics.observed_samples == original.diagnostics.observed_samples);

  // A document exactly as the first layout's writer produced it (disk form, shared lobe).
  const nlohmann::json stored = nlohmann::json::parse(R"({
    "schema": "brdfmap.fit/1",
    "parameters": { "rho_d": [0.1, 0.08, 0.05], "fresnel_r0": [0.04, 0.05, 0.06],
      "lobes": [ { "form": "disk", "rho_s": 1.0, "phi0": 0.4,
                   "u": { "weights": [0.25, 0.5, 0.25], "offset": -0.2, "spacing": 0.1, "period": 0 },
                   "v": { "weights": [0.5, 0.5], "offset": -0.1, "spacing": 0.1, "period": 0 } } ] },
    "options": { "quality": "standard", "M": 16, "N": 16, "missing": "em", "prior_weight": 0.05,
                 "rs": "auto", "density": "disk", "phi_period": 360, "per_channel": false,
                 "printed_appendix_update": false, "theta_bins": 72, "phi_bins": 64,
                 "max_outer_iterations": 4, "max_inner_iterations": 120, "tolerance": 0.0001 },
    "diagnostics": { "status": "converged", "reason": "", "outer_iterations": 3,
                     "inner_iterations": 300, "objective_trace": [-1.5, -1.25],
                     "timings_seconds": { "total": 0.5 }, "notes": [],
                     "observed_samples": 82944, "missing_samples": 0 } })");
  const FitResult old = fit_result_from_json(stored);
  CHECK(old.parameters.lobes.at(0).form == DensityForm::projected_disk);
  CHECK(old.parameters.fresnel_rise[0] == 1.0 - 0.04);
  CHECK(old.parameters.fresnel_rise[2] == 1.0 - 0.06);
  CHECK(old.parameters.fresnel_exponent == kSchlickRiseExponent);
  CHECK(old.options.rise_exponent == RiseExponent::schlick);
  CHECK(old.options.density_form == DensityForm::projected_disk);
  CHECK(old.options.amplitude == AmplitudeMode::schlick);
  CHECK(old.diagnostics.status == FitStatus::converged);
  // Written back, it has the current layout and reads to the same values.
  const nlohmann::json rewritten = fit_result_to_json(old);
  CHECK(rewritten.at("parameters").contains("fresnel_rise"));
  CHECK(rewritten.at("options").at("amplitude") == "schlick");
  CHECK(fit_result_to_json(fit_result_from_json(rewritten)) == rewritten);
}

TEST_CASE("fit.json reader checks the new fields when present", "[json]") {
  const nlohmann::json good = fit_result_to_json(extended_result());
  nlohmann::json bad = good;
  bad["parameters"]["fresnel_rise"] = {0.1, 0.2};
  CHECK(format_error_of(bad).find("parameters.fresnel_rise") != std::string::npos);
  bad = good;
  bad["parameters"]["fresnel_exponent"] = 0.0;
  CHECK(format_error_of(bad).find("parameters.fresnel_exponent") != std::string::npos);
  bad = good;
  bad["parameters"]["fresnel_exponent"] = "five";
  CHECK(format_error_of(bad).find("parameters.fresnel_exponent") != std::string::npos);
  bad = good;
  bad["options"]["rise_exponent"] = "3";
  CHECK(format_error_of(bad).find("options.rise_exponent") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][1]["alpha_y"] = 0.0;
  CHECK(format_error_of(bad).find("parameters.lobes[1].alpha_y") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][0]["alpha_x"] = "wide";
  CHECK(format_error_of(bad).find("parameters.lobes[0].alpha_x") != std::string::npos);
  bad = good;
  bad["options"]["amplitude"] = "huge";
  CHECK(format_error_of(bad).find("options.amplitude") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][1]["profile"] = "lorentz";
  CHECK(format_error_of(bad).find("parameters.lobes[1].profile") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][1]["profile_nu"] = 0.0;
  CHECK(format_error_of(bad).find("parameters.lobes[1].profile_nu") != std::string::npos);
  bad = good;
  bad["parameters"]["lobes"][1]["profile_beta"] = -1.0;
  CHECK(format_error_of(bad).find("parameters.lobes[1].profile_beta") != std::string::npos);
  bad = good;
  bad["options"]["profile"] = "gaussian";
  CHECK(format_error_of(bad).find("options.profile") != std::string::npos);
  bad = good;
  bad["options"]["isotropy"] = true;
  CHECK(format_error_of(bad).find("options.isotropy") != std::string::npos);
  bad = good;
  bad["diagnostics"]["isotropic"] = "yes";
  CHECK(format_error_of(bad).find("diagnostics.isotropic") != std::string::npos);
  bad = good;
  bad["diagnostics"]["noise"]["relative_sigma"] = -0.1;
  CHECK(format_error_of(bad).find("diagnostics.noise.relative_sigma") != std::string::npos);
  bad = good;
  bad["diagnostics"]["noise"]["estimated"] = false;
  CHECK(format_error_of(bad).find("diagnostics.noise.weighted") != std::string::npos);
  bad = good;
  bad["diagnostics"]["noise"].erase("additive_sigma");
  CHECK(format_error_of(bad).find("diagnostics.noise.additive_sigma") != std::string::npos);
  bad = good;
  bad["options"]["noise_weighting"] = "strong";
  CHECK(format_error_of(bad).find("options.noise_weighting") != std::string::npos);
  bad = good;
  bad["diagnostics"]["amplitude_exceeds_bound"] = 1;
  CHECK(format_error_of(bad).find("diagnostics.amplitude_exceeds_bound") != std::string::npos);
  bad = good;
  bad["diagnostics"]["quality"]["channels"].erase("b");
  CHECK(format_error_of(bad).find("diagnostics.quality.channels.b") != std::string::npos);
  bad = good;
  bad["diagnostics"]["quality"]["worst_region"]["share"] = 1.5;
  CHECK(format_error_of(bad).find("diagnostics.quality.worst_region.share") != std::string::npos);
  bad = good;
  bad["diagnostics"]["quality"]["worst_region"]["samples"] = -1;
  CHECK(format_error_of(bad).find("diagnostics.quality.worst_region.samples") != std::string::npos);
  bad = good;
  bad["diagnostics"]["quality"].erase("still_moving");
  CHECK(format_error_of(bad).find("diagnostics.quality.still_moving") != std::string::npos);
  bad = good;
  bad["diagnostics"]["quality"] = 0.5;
  CHECK(format_error_of(bad).find("diagnostics.quality") != std::string::npos);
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
                                                 {"amplitude", "schlick"},
                                                 {"isotropy", "anisotropic"},
                                                 {"phi_period", "180"},
                                                 {"per_channel", "true"}});
  CHECK(o.m_components == 20);
  CHECK(o.n_components == 12);
  CHECK(o.missing_mode == MissingMode::prior);
  CHECK(o.prior_weight == 0.2);
  CHECK(o.fresnel_range == FresnelRange::metal);
  CHECK(o.quality == Quality::draft);
  CHECK(o.density_form == DensityForm::separable);
  CHECK(o.amplitude == AmplitudeMode::schlick);
  CHECK(o.isotropy == Isotropy::anisotropic);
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
  CHECK_THROWS_AS(fit_options_from_strings({{"amplitude", "fixed"}}), InvalidArgument);
  CHECK_THROWS_AS(fit_options_from_strings({{"isotropy", "radial"}}), InvalidArgument);
  CHECK(fit_options_from_strings({{"isotropy", "auto"}}).isotropy == Isotropy::automatic);
  CHECK(fit_options_from_strings({{"density", "elliptical"}}).density_form ==
        DensityForm::elliptical);
  // Defaults when not given.
  const FitOptions defaults = fit_options_from_strings({});
  CHECK(defaults.amplitude == AmplitudeMode::free);
  CHECK(defaults.isotropy == Isotropy::automatic);
  CHECK(defaults.density_form == DensityForm::elliptical);
  // Every key fit_options_to_strings writes is an accepted key, and every accepted key is
  // written.
  const auto strings = fit_options_to_strings(o);
  std::size_t keys = 0;
  for (const char* const* k = fit_option_keys(); *k; ++k) {
    ++keys;
    CHECK(strings.count(*k) == 1);
  }
  CHECK(strings.size() == keys);
  // Round trip through strings.
  const FitOptions again = fit_options_from_strings(fit_options_to_strings(o));
  CHECK(again.m_components == o.m_components);
  CHECK(again.amplitude == o.amplitude);
  CHECK(again.isotropy == o.isotropy);
  CHECK(again.phi_period == Approx(o.phi_period));
  CHECK(again.per_channel_lobe == o.per_channel_lobe);
}

TEST_CASE("option validation and the quality presets", "[options]") {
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
}

namespace {

/// Every enumerator of E has one printed name that parses back to it, aliases parse to their
/// enumerator, no spelling is used twice, and a wrong name is refused naming the accepted ones.
template <class E>
void check_enum_names(std::initializer_list<E> all) {
  INFO(EnumNames<E>::noun);
  std::set<std::string> spellings;
  for (const EnumName<E>& entry : EnumNames<E>::entries) {
    CHECK(spellings.insert(entry.name).second);
    CHECK(parse_enum<E>(entry.name) == entry.value);
  }
  CHECK(enum_names<E>().size() == all.size());
  for (E value : all) {
    CHECK(std::string(to_string(value)) != "?");
    CHECK(parse_enum<E>(to_string(value)) == value);
  }
  try {
    parse_enum<E>("no-such-name");
    FAIL("a wrong name was accepted");
  } catch (const InvalidArgument& e) {
    CHECK(std::string(e.what()) == std::string(EnumNames<E>::noun) + " 'no-such-name': expected one of " +
                                       enum_name_list<E>());
  }
}

}  // namespace

TEST_CASE("enumeration names: one table per enumeration, printed and parsed from it", "[options]") {
  check_enum_names({Quality::draft, Quality::standard, Quality::high});
  check_enum_names({MissingMode::prior, MissingMode::em, MissingMode::both});
  check_enum_names({FresnelRange::metal, FresnelRange::dielectric, FresnelRange::automatic});
  check_enum_names({DensityForm::separable, DensityForm::slope_space, DensityForm::projected_disk,
                    DensityForm::elliptical});
  check_enum_names({AmplitudeMode::free, AmplitudeMode::bounded, AmplitudeMode::schlick});
  check_enum_names({RiseExponent::automatic, RiseExponent::schlick, RiseExponent::linear});
  check_enum_names({Isotropy::automatic, Isotropy::isotropic, Isotropy::anisotropic});
  check_enum_names({ProfileShape::mixture, ProfileShape::student_t});
  check_enum_names({ProfileMode::automatic, ProfileMode::mixture, ProfileMode::student_t});
  check_enum_names({TailIndex::automatic, TailIndex::ggx, TailIndex::free});
  check_enum_names({NoiseWeighting::automatic, NoiseWeighting::off});
  // The names every front end has accepted (fit.json documents hold them), and the aliases.
  CHECK(enum_names<DensityForm>() == std::vector<std::string>{"elliptical", "disk", "separable", "slope"});
  CHECK(parse_enum<DensityForm>("slope_space") == DensityForm::slope_space);
  CHECK(parse_enum<DensityForm>("projected_disk") == DensityForm::projected_disk);
  CHECK(enum_names<RiseExponent>() == std::vector<std::string>{"auto", "5", "1"});
  CHECK(parse_enum<TailIndex>("automatic") == TailIndex::automatic);
  CHECK(std::string(to_string(ProfileShape::student_t)) == "student-t");
}

TEST_CASE("option rows: defaults from FitOptions, values, notes and legacy values parse", "[options]") {
  std::set<std::string> keys, flags;
  for (const FitOptionRow& row : fit_option_table()) {
    INFO("option " << row.key);
    CHECK(keys.insert(row.key).second);
    CHECK(flags.insert(row.flag).second);
    // The default is the struct's: setting it on a default FitOptions changes nothing.
    FitOptions o;
    row.set(o, row.default_text());
    CHECK(fit_options_to_strings(o) == fit_options_to_strings(FitOptions{}));
    // The help line is prose: the values and the default are added from the row.
    CHECK(std::string(row.help).find("default") == std::string::npos);
    CHECK(fit_option_help(row).find("default " + fit_option_default(row)) != std::string::npos);
    if (row.kind == FitOptionKind::text) {
      REQUIRE(!row.names.empty());
      for (const std::string& name : row.names) {
        row.set(o, name);
        CHECK(row.text(o) == name);
      }
      for (const auto& [name, note] : row.notes) CHECK(std::count(row.names.begin(), row.names.end(), name) == 1);
      CHECK_THROWS_WITH(row.set(o, "no-such-name"), Catch::Contains(std::string("fit option '") + row.key + "'"));
    } else {
      CHECK(row.names.empty());
      CHECK(row.notes.empty());
    }
    CHECK(row.range.has_value() == (row.kind == FitOptionKind::integer || row.kind == FitOptionKind::number));
    if (row.absent_in_older_documents) {
      FitOptions older;
      CHECK_NOTHROW(row.set(older, *row.absent_in_older_documents));
      CHECK(row.text(older) == *row.absent_in_older_documents);
    }
  }
}

TEST_CASE("option ranges: validate() checks each row's range, ends included or not", "[options]") {
  for (const FitOptionRow& row : fit_option_table()) {
    if (!row.range) continue;
    INFO("option " << row.key);
    const FitOptionRange& range = *row.range;
    const double step = row.kind == FitOptionKind::integer ? 1.0 : 1e-6 * std::max(1.0, range.maximum);
    auto accepts = [&](double value) {
      FitOptions o;
      row.set(o, row.kind == FitOptionKind::integer ? std::to_string(static_cast<long long>(value))
                                                    : std::to_string(value));
      try {
        o.validate();
        return true;
      } catch (const InvalidArgument& e) {
        CHECK(std::string(e.what()).find(std::string("fit option '") + row.key + "': expected " +
                                         fit_option_values(row)) == 0);
        return false;
      }
    };
    CHECK(accepts(range.maximum) == !range.maximum_excluded);
    CHECK_FALSE(accepts(range.maximum + step));
    if (!range.divides_maximum) {
      CHECK(accepts(range.minimum) == (!range.minimum_excluded || (range.zero_is_preset && range.minimum == 0.0)));
      CHECK(accepts(range.minimum + step));
      CHECK(accepts(range.maximum - step));
    }
    // Below the range is refused, unless that is the preset's 0.
    if (!(range.zero_is_preset && range.minimum - step == 0.0)) CHECK_FALSE(accepts(range.minimum - step));
    CHECK(accepts(0.0) == (range.zero_is_preset || (range.minimum == 0.0 && !range.minimum_excluded)));
  }
  // The ranges as they have been documented (what older fit.json documents and scripts hold).
  auto valid = [](std::map<std::string, std::string> values) {
    try {
      fit_options_from_strings(values);
      return true;
    } catch (const InvalidArgument&) {
      return false;
    }
  };
  CHECK(valid({{"M", "256"}}));
  CHECK_FALSE(valid({{"M", "257"}}));
  CHECK_FALSE(valid({{"theta_bins", "7"}}));
  CHECK(valid({{"phi_bins", "8"}}));
  CHECK(valid({{"max_inner_iterations", "100000"}}));
  CHECK_FALSE(valid({{"max_outer_iterations", "1001"}}));
  CHECK(valid({{"prior_weight", "1000"}}));
  CHECK_FALSE(valid({{"prior_weight", "inf"}}));
  CHECK_FALSE(valid({{"tolerance", "1"}}));
  CHECK(valid({{"phi_period", "120"}}));
  CHECK(valid({{"phi_period", "360"}}));
  CHECK_FALSE(valid({{"phi_period", "100"}}));
  CHECK_FALSE(valid({{"phi_period", "0"}}));
  CHECK_FALSE(valid({{"phi_period", "720"}}));
  FitOptions radians;
  radians.phi_period = kTwoPi;  // a full turn set in radians is 360 degrees exactly
  CHECK_NOTHROW(radians.validate());
  CHECK(find_fit_option("phi_period")->text(radians) == "360");
}

TEST_CASE("fit.json round-trips the coated body, the log-ratio stage and the verdict", "[json]") {
  FitResult original = extended_result();
  original.parameters.body = {BodyKind::coated, 0.37};
  original.options.log_ratio_stage = LogRatioStage::cauchy;
  original.options.body = BodyChoice::coated;
  LogRatioStageReport& r = original.diagnostics.log_ratio;
  r.ran = r.taken = true;
  r.reason = "kept";
  r.current_holdout_log = 0.6;
  r.candidate_holdout_log = 0.2;
  r.coated_holdout_log = 0.2;
  r.profile_holdout_log = 0.15;
  r.body = BodyKind::coated;
  r.down_weighted.values = 12;
  r.down_weighted.compared = 300;
  r.down_weighted.per_channel = {10, 2, 0};
  r.down_weighted.theta_i_min_deg = 60.0;
  r.down_weighted.in_region = 9;
  original.diagnostics.verdict.measured_floor = {0.1, 0.2, 0.3};
  original.diagnostics.verdict.diffuse_lost = true;
  original.diagnostics.verdict.line = "the diffuse is lost";
  original.diagnostics.verdict.highlight_missed = true;
  original.diagnostics.verdict.highlight.samples = 64;
  original.diagnostics.verdict.highlight.median_log_ratio = -0.4;
  original.diagnostics.verdict.highlight_tinted = true;
  original.diagnostics.verdict.highlight.channel_median_log_ratio = {-0.1, -0.45, -0.4};
  original.diagnostics.verdict.highlight.channel_peak_width_deg = {1.5, 1.6, 1.8};
  original.diagnostics.verdict.highlight.theta_i_max_deg = 60.0;
  original.diagnostics.verdict.dark.samples = 3;
  original.diagnostics.verdict.dark.share = 0.28;
  original.diagnostics.verdict.dark.log_ratio_rms_without = 0.369;
  original.diagnostics.verdict.dark.predicted_max = 0.48;
  original.diagnostics.verdict.dark.theta_o_max_deg = 79.0;
  original.diagnostics.quality.log_ratio_rms = 0.42;
  original.diagnostics.quality.channels[1].log_ratio_rms = 0.5;
  original.diagnostics.quality.worst_log_region.share = 0.7;
  const FitResult back = fit_result_from_json(nlohmann::json::parse(fit_result_to_json(original).dump()));
  CHECK(back.parameters.body.kind == BodyKind::coated);
  CHECK(back.parameters.body.grazing == 0.37);
  CHECK(back.options.log_ratio_stage == LogRatioStage::cauchy);
  CHECK(back.options.body == BodyChoice::coated);
  CHECK(back.diagnostics.log_ratio.taken);
  CHECK(back.diagnostics.log_ratio.candidate_holdout_log == 0.2);
  CHECK(back.diagnostics.log_ratio.profile_holdout_log == 0.15);
  CHECK(back.diagnostics.log_ratio.down_weighted.per_channel[0] == 10);
  CHECK(back.diagnostics.log_ratio.down_weighted.in_region == 9);
  CHECK(back.diagnostics.verdict.diffuse_lost);
  CHECK(back.diagnostics.verdict.measured_floor[2] == 0.3);
  CHECK(back.diagnostics.verdict.line == "the diffuse is lost");
  CHECK(back.diagnostics.verdict.highlight_missed);
  CHECK(back.diagnostics.verdict.highlight.samples == 64);
  CHECK(back.diagnostics.verdict.highlight.median_log_ratio == -0.4);
  CHECK(back.diagnostics.verdict.highlight_tinted);
  CHECK(back.diagnostics.verdict.highlight.channel_median_log_ratio[1] == -0.45);
  CHECK(back.diagnostics.verdict.highlight.tint() == Approx(0.35));
  CHECK(back.diagnostics.verdict.highlight.channel_peak_width_deg[2] == 1.8);
  CHECK(back.diagnostics.verdict.highlight.peak_width_spread() == Approx(0.2));
  CHECK(back.diagnostics.verdict.highlight.theta_i_max_deg == 60.0);
  CHECK(back.diagnostics.verdict.dark.samples == 3);
  CHECK(back.diagnostics.verdict.dark.share == 0.28);
  CHECK(back.diagnostics.verdict.dark.log_ratio_rms_without == 0.369);
  CHECK(back.diagnostics.verdict.dark.predicted_max == 0.48);
  CHECK(back.diagnostics.verdict.dark.theta_o_max_deg == 79.0);
  CHECK(back.diagnostics.quality.log_ratio_rms == 0.42);
  CHECK(back.diagnostics.quality.channels[1].log_ratio_rms == 0.5);
  CHECK(back.diagnostics.quality.worst_log_region.share == 0.7);
  nlohmann::json bad = fit_result_to_json(original);
  bad["parameters"]["body"]["grazing"] = 1.5;
  CHECK(format_error_of(bad).find("parameters.body.grazing") != std::string::npos);
  bad = fit_result_to_json(original);
  bad["parameters"]["body"]["kind"] = "oren-nayar";
  CHECK(format_error_of(bad).find("parameters.body.kind") != std::string::npos);
}

TEST_CASE("fit.json keeps the measured response beside the material and reads documents without it", "[json]") {
  FitResult original = extended_result();
  original.parameters.response.disk_sigma = 0.03;
  original.options.measured_response = MeasuredResponseMode::off;
  original.diagnostics.log_ratio.response_trials = {{0.01, 0.12}, {0.03, 0.09}};
  const nlohmann::json written = fit_result_to_json(original);
  CHECK(written.at("measured_response").at("disk_sigma") == 0.03);
  CHECK_FALSE(written.at("parameters").contains("measured_response"));  // not the material's
  const FitResult back = fit_result_from_json(nlohmann::json::parse(written.dump()));
  CHECK(back.parameters.response.disk_sigma == 0.03);
  CHECK(back.options.measured_response == MeasuredResponseMode::off);
  REQUIRE(back.diagnostics.log_ratio.response_trials.size() == 2);
  CHECK(back.diagnostics.log_ratio.response_trials[1].disk_sigma == 0.03);
  CHECK(back.diagnostics.log_ratio.response_trials[1].holdout_log == 0.09);
  // An older document: no response (the identity), no trials, the option's legacy value.
  nlohmann::json older = written;
  older.erase("measured_response");
  older["options"].erase("measured_response");
  older["diagnostics"]["log_ratio"].erase("response_trials");
  const FitResult old = fit_result_from_json(older);
  CHECK(old.parameters.response.identity());
  CHECK(old.options.measured_response == MeasuredResponseMode::off);
  CHECK(old.diagnostics.log_ratio.response_trials.empty());
  nlohmann::json bad = written;
  bad["measured_response"]["disk_sigma"] = 0.5;
  CHECK(format_error_of(bad).find("measured_response.disk_sigma") != std::string::npos);
  bad = written;
  bad["diagnostics"]["log_ratio"]["response_trials"] = {{{"disk_sigma", 0.01}}};
  CHECK(format_error_of(bad).find("response_trials[0]") != std::string::npos);
}

TEST_CASE("fit.json keeps the lens distortion and its trials, and reads documents written before them", "[json]") {
  FitResult original = extended_result();
  original.parameters.response.distortion = 0.0235;
  original.diagnostics.log_ratio.distortion_trials = {{0.019, 0.131}, {0.0, 0.135}, {0.02, 0.129}};
  original.diagnostics.log_ratio.distortion_holdout_log = 0.127;
  const nlohmann::json written = fit_result_to_json(original);
  CHECK(written.at("measured_response").at("distortion") == 0.0235);
  const FitResult back = fit_result_from_json(nlohmann::json::parse(written.dump()));
  CHECK(back.parameters.response.distortion == 0.0235);
  CHECK(back.parameters.response.distorted());
  REQUIRE(back.diagnostics.log_ratio.distortion_trials.size() == 3);
  CHECK(back.diagnostics.log_ratio.distortion_trials[2].distortion == 0.02);
  CHECK(back.diagnostics.log_ratio.distortion_trials[2].holdout_log == 0.129);
  CHECK(back.diagnostics.log_ratio.distortion_holdout_log == 0.127);
  // Written before the lens: no distortion, no trials.
  nlohmann::json older = written;
  older["measured_response"].erase("distortion");
  older["diagnostics"]["log_ratio"].erase("distortion_trials");
  older["diagnostics"]["log_ratio"].erase("distortion_holdout_log");
  const FitResult old = fit_result_from_json(older);
  CHECK(old.parameters.response.distortion == 0.0);
  CHECK(old.diagnostics.log_ratio.distortion_trials.empty());
  nlohmann::json bad = written;
  bad["measured_response"]["distortion"] = 0.5;
  CHECK(format_error_of(bad).find("measured_response.distortion") != std::string::npos);
  bad = written;
  bad["diagnostics"]["log_ratio"]["distortion_trials"] = {{{"distortion", 0.01}}};
  CHECK(format_error_of(bad).find("distortion_trials[0]") != std::string::npos);
}
