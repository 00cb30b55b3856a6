// assess_fit_quality (core/fit/fit_quality.h): errors on the observed samples and the worst
// theta_i x theta_o region, against models whose errors are known exactly.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "fit/fit_quality.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/brdf_table.h"

using namespace brdfmap;

namespace {

/// Grid of the tests: theta 0, 5, ..., 85 deg, phi every 30 deg, so every 15-degree cell holds
/// three theta nodes (the cell of node index n is n / 3).
constexpr double kThetaStep = 5.0;
constexpr int kNodesPerCell = 3;

/// Node index (5-degree steps) of an elevation on the grid.
int node_of(double theta) { return static_cast<int>(std::lround(radians_to_degrees(theta) / kThetaStep)); }

/// The truth: anisotropic GGX, coloured so the channels differ.
GgxParameters truth_parameters() {
  GgxParameters p;
  p.alpha_x = 0.25;
  p.alpha_y = 0.15;
  p.r0 = {0.04, 0.06, 0.08};
  p.rho_d = {0.2, 0.1, 0.05};
  p.tangent_angle = 0.3;
  return p;
}

/// The truth times `factor` where `wrong(k1, k2)` holds, the truth elsewhere.
class DistortedModel final : public BrdfFunction {
 public:
  template <typename Predicate>
  DistortedModel(const BrdfFunction& truth, double factor, Predicate wrong)
      : truth_(truth), factor_(factor), wrong_(wrong) {}

  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override {
    std::optional<Rgb> value = truth_.evaluate(k1, k2);
    if (value && wrong_(k1, k2)) {
      for (double& v : *value) v *= factor_;
    }
    return value;
  }

 private:
  const BrdfFunction& truth_;
  double factor_;
  std::function<bool(const Vec3&, const Vec3&)> wrong_;
};

/// The table of the tests: the truth on the 5-degree grid, samples with theta above 80 deg
/// missing, plus an observed sample with a NaN value and one on the horizon (neither counts).
BrdfTable test_table(const BrdfFunction& truth) {
  MissingMask mask;
  mask.theta_cutoff_deg = 80.0;
  BrdfTable table = sample_table(truth, SynthGrid::regular(kThetaStep, 85.0, 30.0), mask);
  BrdfSample nan_sample;
  nan_sample.theta_i = degrees_to_radians(20.0);
  nan_sample.theta_o = degrees_to_radians(20.0);
  nan_sample.value = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.1};
  table.samples.push_back(nan_sample);
  BrdfSample horizon;
  horizon.theta_i = degrees_to_radians(30.0);
  horizon.theta_o = kHalfPi;
  horizon.value = {5.0, 5.0, 5.0};
  table.samples.push_back(horizon);
  table.grid.reset();
  return table;
}

/// Samples the quality must compare: observed, finite, theta <= 80 deg.
std::size_t compared_samples(const BrdfTable& table) {
  std::size_t count = 0;
  for (const BrdfSample& s : table.samples) {
    if (!s.missing && std::isfinite(s.value[1]) && node_of(s.theta_o) < 18) ++count;
  }
  return count;
}

/// Sum over channels of (f cos theta_i)^2 per 15-degree cell (6 x 6, theta_i major).
std::array<double, 36> squared_cos_values_per_cell(const BrdfTable& table) {
  std::array<double, 36> sums{};
  for (const BrdfSample& s : table.samples) {
    if (s.missing || !std::isfinite(s.value[1]) || node_of(s.theta_o) >= 18) continue;
    const int cell = node_of(s.theta_i) / kNodesPerCell * 6 + node_of(s.theta_o) / kNodesPerCell;
    for (int c = 0; c < 3; ++c) {
      const double v = s.value[c] * std::cos(s.theta_i);
      sums[cell] += v * v;
    }
  }
  return sums;
}

}  // namespace

TEST_CASE("fit quality: the truth itself has no error and no worst region", "[quality]") {
  const AnisotropicGgx truth(truth_parameters());
  const BrdfTable table = test_table(truth);
  const FitQuality q = assess_fit_quality(table, truth);
  CHECK(q.assessed);
  CHECK(q.samples == compared_samples(table));
  // 17 elevations (0..80 deg) x 12 azimuths, incidence and view; the NaN and horizon samples
  // are left out.
  CHECK(q.samples == 17u * 12u * 17u * 12u);
  for (int c = 0; c < 3; ++c) {
    CHECK(q.channels[c].rel_rms_cos == 0.0);
    CHECK(q.channels[c].log_rms == 0.0);
  }
  CHECK(q.rel_rms_cos == 0.0);
  CHECK(q.log_rms == 0.0);
  CHECK(q.worst_region.samples == 0);
  CHECK(q.worst_region.share == 0.0);
  // The fitter's fields are left alone.
  CHECK(q.last_relative_change == 0.0);
  CHECK_FALSE(q.still_moving);
}

TEST_CASE("fit quality: a model scaled by 1.1 has relative RMS 0.1 and its worst region where "
          "the cosine-weighted values are largest", "[quality]") {
  const AnisotropicGgx truth(truth_parameters());
  const BrdfTable table = test_table(truth);
  const DistortedModel scaled(truth, 1.1, [](const Vec3&, const Vec3&) { return true; });
  const FitQuality q = assess_fit_quality(table, scaled);
  REQUIRE(q.assessed);
  for (int c = 0; c < 3; ++c) {
    CHECK(std::fabs(q.channels[c].rel_rms_cos - 0.1) < 1e-9);
    // log(1 + 1.1 x) - log(1 + x) lies in (0, log 1.1) for x > 0.
    CHECK(q.channels[c].log_rms > 0.0);
    CHECK(q.channels[c].log_rms < std::log(1.1));
  }
  CHECK(std::fabs(q.rel_rms_cos - 0.1) < 1e-9);
  CHECK(q.log_rms > 0.0);
  CHECK(q.log_rms < std::log(1.1));

  // The residual is 0.1 f cos theta_i everywhere, so each cell's share of it is its share of
  // sum (f cos theta_i)^2.
  const std::array<double, 36> sums = squared_cos_values_per_cell(table);
  double total = 0.0;
  int largest = 0;
  for (int cell = 0; cell < 36; ++cell) {
    total += sums[cell];
    if (sums[cell] > sums[largest]) largest = cell;
  }
  const ResidualRegion& w = q.worst_region;
  CHECK(w.theta_i_min_deg == 15.0 * (largest / 6));
  CHECK(w.theta_i_max_deg == 15.0 * (largest / 6 + 1));
  CHECK(w.theta_o_min_deg == 15.0 * (largest % 6));
  CHECK(w.theta_o_max_deg == 15.0 * (largest % 6 + 1));
  CHECK(std::fabs(w.share - sums[largest] / total) < 1e-9);
  CHECK(std::fabs(w.rel_rms_cos - 0.1) < 1e-9);
  CHECK(w.samples > 0);
  // A cell holds 3 x 3 theta pairs of 12 x 12 azimuths (theta 0 has 12 repeated azimuths too).
  CHECK(w.samples == (largest % 6 == 5 ? 2u : 3u) * (largest / 6 == 5 ? 2u : 3u) * 144u);
}

TEST_CASE("fit quality: a model wrong in one theta cell reports that cell with the whole "
          "residual", "[quality]") {
  const AnisotropicGgx truth(truth_parameters());
  const BrdfTable table = test_table(truth);
  // Wrong only for theta_i in [30, 45) and theta_o in [60, 75) degrees.
  const auto in_cell = [](const Vec3& k1, const Vec3& k2) {
    const int i = node_of(spherical_from_direction(k1).theta);
    const int o = node_of(spherical_from_direction(k2).theta);
    return i / kNodesPerCell == 2 && o / kNodesPerCell == 4;
  };
  const DistortedModel local(truth, 1.5, in_cell);
  const FitQuality q = assess_fit_quality(table, local);
  REQUIRE(q.assessed);
  const ResidualRegion& w = q.worst_region;
  CHECK(w.theta_i_min_deg == 30.0);
  CHECK(w.theta_i_max_deg == 45.0);
  CHECK(w.theta_o_min_deg == 60.0);
  CHECK(w.theta_o_max_deg == 75.0);
  CHECK(w.share == Approx(1.0).epsilon(1e-12));
  CHECK(std::fabs(w.rel_rms_cos - 0.5) < 1e-9);
  CHECK(w.samples == 9u * 144u);
  // Overall: the cell's residual over everything's values.
  const std::array<double, 36> sums = squared_cos_values_per_cell(table);
  double total = 0.0;
  for (double s : sums) total += s;
  CHECK(std::fabs(q.rel_rms_cos - 0.5 * std::sqrt(sums[2 * 6 + 4] / total)) < 1e-9);
  CHECK(q.rel_rms_cos < 0.5);
  CHECK(q.log_rms > 0.0);
}

TEST_CASE("fit quality: nothing to compare is not assessed", "[quality]") {
  const AnisotropicGgx truth(truth_parameters());
  BrdfTable table;
  CHECK_FALSE(assess_fit_quality(table, truth).assessed);
  BrdfSample missing;
  missing.missing = true;
  missing.value = {std::nan(""), std::nan(""), std::nan("")};
  table.samples.push_back(missing);
  const FitQuality q = assess_fit_quality(table, truth);
  CHECK_FALSE(q.assessed);
  CHECK(q.samples == 0);
  CHECK(q.rel_rms_cos == 0.0);
}
