// The fit's shared model values (core/fit/sample_values.h) and the bit-for-bit identity of
// fitted parameters (core/model/model_parameters.h identical()).
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "fit/fit_quality.h"
#include "fit/sample_preparation.h"
#include "fit/sample_directions.h"
#include "fit/sample_values.h"
#include "model/fitted_brdf.h"
#include "synth/sample_table.h"

using namespace brdfmap;

namespace {

FitParameters a_model() {
  FitParameters p;
  p.rho_d = {0.3, 0.2, 0.1};
  p.fresnel_r0 = {0.04, 0.05, 0.06};
  p.fresnel_rise = {0.96, 0.95, 0.94};
  DensityParameters lobe = ggx_lobe(0.2, 0.1, 0.3);
  lobe.profile_nu = 3.0;
  lobe.profile_beta = 1.5;
  p.lobes = {lobe};
  return p;
}

bool same_bits(const Rgb& a, const Rgb& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("identical parameters: every field counts, bit for bit", "[sample_values]") {
  const FitParameters p = a_model();
  CHECK(identical(p, p));
  std::vector<FitParameters> changed(14, p);
  changed[0].rho_d[2] = 0.1000000001;
  changed[1].fresnel_r0[0] = 0.05;
  changed[2].fresnel_rise[1] = 0.9;
  changed[3].fresnel_exponent = 1.0;
  changed[4].body.kind = BodyKind::coated;
  changed[5].body.grazing = 0.5;
  changed[6].lobes[0].alpha_y = 0.11;
  changed[7].lobes[0].profile_nu = 3.0000000000000004;
  changed[8].lobes[0].u.weights = {0.5, 0.5};
  changed[9].lobes[0].phi0 = -0.3;
  changed[10].response.tilt_x = 0.01;
  changed[11].response.distortion = 0.019;
  changed[12].lobes.push_back(p.lobes[0]);
  changed[13].body.grazing = -0.0;  // +0 and -0 differ: bit for bit
  for (std::size_t k = 0; k < changed.size(); ++k) {
    INFO("change " << k);
    CHECK_FALSE(identical(p, changed[k]));
  }
}

TEST_CASE("sample values: FittedBrdf's values, recomputed only for other parameters or directions",
          "[sample_values]") {
  const FitParameters p = a_model();
  const FittedBrdf brdf(p);
  const BrdfTable table = sample_table(brdf, SynthGrid::regular(15.0, 75.0, 30.0));
  const std::vector<PreparedSample> samples = prepare_samples(table).samples;
  REQUIRE(samples.size() > 100);
  SampleValues values;
  const std::vector<Rgb>& first = values.of(p, samples);
  REQUIRE(first.size() == samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) CHECK(same_bits(first[i], *brdf.evaluate(samples[i].k1, samples[i].k2)));
  // The same parameters (a copy) at the same directions (a copy): the values kept.
  const FitParameters copy = p;
  const std::vector<PreparedSample> same = samples;
  CHECK(&values.of(copy, same) == &first);
  CHECK(same_bits(values.of(copy, same)[7], first[7]));
  // Other parameters: their values.
  FitParameters other = p;
  other.fresnel_r0[1] = 0.5;
  const FittedBrdf other_brdf(other);
  CHECK(same_bits(values.of(other, samples)[5], *other_brdf.evaluate(samples[5].k1, samples[5].k2)));
  // Other directions (one sample's k2 moved): recomputed there.
  values.of(p, samples);
  std::vector<PreparedSample> moved = samples;
  moved[3].k2 = samples[4].k2;
  CHECK(same_bits(values.of(p, moved)[3], *brdf.evaluate(moved[3].k1, moved[3].k2)));
}

TEST_CASE("fit quality from the fitter's samples and a model's values equals the table's, bit for bit",
          "[sample_values][quality]") {
  const FitParameters p = a_model();
  FitParameters truth_params = p;
  truth_params.lobes[0].alpha_x = 0.25;
  const BrdfTable table = sample_table(FittedBrdf(truth_params), SynthGrid::regular(10.0, 85.0, 30.0));
  const std::vector<PreparedSample> samples = prepare_samples(table).samples;
  const FitQuality from_table = assess_fit_quality(table, FittedBrdf(p));
  const FitQuality from_values = assess_fit_quality(samples, model_values(p, samples));
  CHECK(from_values.samples == from_table.samples);
  CHECK(std::memcmp(&from_values.rel_rms_cos, &from_table.rel_rms_cos, sizeof(double)) == 0);
  CHECK(std::memcmp(&from_values.log_rms, &from_table.log_rms, sizeof(double)) == 0);
  CHECK(std::memcmp(&from_values.log_ratio_rms, &from_table.log_ratio_rms, sizeof(double)) == 0);
  for (int c = 0; c < 3; ++c) {
    CHECK(std::memcmp(&from_values.channels[c], &from_table.channels[c], sizeof(ChannelQuality)) == 0);
  }
  CHECK(from_values.worst_region.share == from_table.worst_region.share);
  CHECK(from_values.worst_region.theta_i_min_deg == from_table.worst_region.theta_i_min_deg);
  CHECK(from_values.worst_log_region.share == from_table.worst_log_region.share);
  CHECK(from_values.worst_log_region.samples == from_table.worst_log_region.samples);
}

TEST_CASE("model values with g once per distinct direction equal FittedBrdf::evaluate's, bit for bit",
          "[sample_values]") {
  FitParameters one = a_model();
  one.body.kind = BodyKind::coated;
  one.body.grazing = 0.4;
  FitParameters three = a_model();
  three.lobes = {ggx_lobe(0.3, 0.3, 0.0), three.lobes[0], ggx_lobe(0.05, 0.2, 1.0)};
  FitParameters massless = a_model();
  massless.lobes[0].profile = ProfileShape::mixture;
  massless.lobes[0].u.weights = {0.0};
  const BrdfTable table = sample_table(FittedBrdf(a_model()), SynthGrid::utia());
  const std::vector<PreparedSample> samples = prepare_samples(table).samples;
  const SampleDirections directions = sample_directions(samples);
  REQUIRE(directions.k1.directions.size() < samples.size() / 100);
  for (const FitParameters* p : {&one, &three, &massless}) {
    const std::vector<Rgb> per_sample = model_values(*p, samples);
    const std::vector<Rgb> indexed = model_values(*p, samples, &directions);
    REQUIRE(indexed.size() == per_sample.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) differing += same_bits(indexed[i], per_sample[i]) ? 0 : 1;
    CHECK(differing == 0);
  }
}
