// The instrument's response (model/measured_response.h, fit/response_samples.h): the node rule
// against a brute-force integral of the projected-disk Gaussian, rotation invariance, the
// identity, and a fit that finds the spot a truth was read through.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "fit/fitter.h"
#include "fit/response_samples.h"
#include "math/errors.h"
#include "synth/coated_paint.h"
#include "table/brdf_table.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"

using namespace brdfmap;

namespace {

FitParameters ggx_plastic(double alpha) {
  FitParameters p;
  p.rho_d = {0.2, 0.3, 0.4};
  p.set_schlick({0.04, 0.04, 0.04});
  p.lobes = {ggx_lobe(alpha, alpha, 0.0)};
  return p;
}

/// The specular part of `material` averaged over the projected-disk Gaussian of `sigma` around
/// k2 by a 401 x 401 midpoint grid over +-6 sigma (the reference the rule is held to).
double brute_force(const FittedBrdf& material, const Vec3& k1, const Vec3& k2, double sigma) {
  constexpr int kSteps = 401;
  const double step = 12.0 * sigma / kSteps;
  double sum = 0.0, weights = 0.0;
  for (int a = 0; a < kSteps; ++a) {
    for (int b = 0; b < kSteps; ++b) {
      const double dx = -6.0 * sigma + (a + 0.5) * step, dy = -6.0 * sigma + (b + 0.5) * step;
      const double x = k2.x + dx, y = k2.y + dy, r2 = x * x + y * y;
      if (r2 >= 1.0 - 1e-6) continue;
      const double w = std::exp(-0.5 * (dx * dx + dy * dy) / (sigma * sigma));
      sum += w * material.specular(k1, Vec3{x, y, std::sqrt(1.0 - r2)})[0];
      weights += w;
    }
  }
  return sum / weights;
}

}  // namespace

TEST_CASE("the instrument's name chooses the spot's chart", "[response]") {
  CHECK(instrument_spot_chart("Mini-Diff V2") == SpotChart::disk);
  CHECK(instrument_spot_chart("Cornell/Kodak gonioreflectometer") == SpotChart::sphere);
  CHECK_FALSE(instrument_spot_chart("a photometric camera").has_value());
  CHECK_FALSE(instrument_spot_chart("").has_value());
}

TEST_CASE("the response's node rule follows the projected-disk Gaussian's integral of a GGX lobe",
          "[response]") {
  for (double alpha : {0.03, 0.08}) {
    const auto material = std::make_shared<FittedBrdf>(ggx_plastic(alpha));
    for (double sigma : {0.015, 0.03}) {
      MeasuredResponse response;
      response.disk_sigma = sigma;
      const AsMeasuredBrdf read(material, response);
      for (double theta_i_deg : {0.0, 40.0, 60.0}) {
        const Vec3 k1 = direction_from_spherical(degrees_to_radians(theta_i_deg), kPi);
        const Vec3 mirror{-k1.x, -k1.y, k1.z};
        const double peak = brute_force(*material, k1, mirror, sigma);
        double worst = 0.0;
        for (double offset_deg : {0.0, 1.0, 2.0, 4.0, 8.0}) {
          for (double azimuth : {0.0, 0.5 * kPi}) {
            const double t = degrees_to_radians(theta_i_deg + (azimuth == 0.0 ? offset_deg : 0.0));
            const double p = azimuth == 0.0 ? 0.0 : degrees_to_radians(offset_deg);
            const Vec3 k2 = direction_from_spherical(std::min(t, degrees_to_radians(85.0)), p);
            const double reference = brute_force(*material, k1, k2, sigma);
            const double diffuse = material->evaluate(k1, k2).value()[0] - material->specular(k1, k2)[0];
            const double rule = read.evaluate(k1, k2).value()[0] - diffuse;
            worst = std::max(worst, std::abs(rule - reference) / peak);
          }
        }
        INFO("alpha " << alpha << " sigma " << sigma << " theta_i " << theta_i_deg << ": worst error " << worst
                      << " of the read peak");
        CHECK(worst < 0.015);
      }
    }
  }
}

TEST_CASE("the sphere chart's cone agrees with the disk's spot where the two charts meet, and widens less at grazing",
          "[response]") {
  const auto material = std::make_shared<FittedBrdf>(ggx_plastic(0.04));
  MeasuredResponse disk, sphere;
  disk.disk_sigma = sphere.disk_sigma = 0.02;
  sphere.chart = SpotChart::sphere;
  const AsMeasuredBrdf on_disk(material, disk), on_sphere(material, sphere);
  const Vec3 normal{0.0, 0.0, 1.0};
  // At normal incidence the charts agree to second order in theta.
  for (double theta_o_deg : {0.0, 1.0, 2.0, 4.0}) {
    const Vec3 k2 = direction_from_spherical(degrees_to_radians(theta_o_deg), 0.3);
    CHECK(on_sphere.evaluate(normal, k2).value()[0] == Approx(on_disk.evaluate(normal, k2).value()[0]).epsilon(0.01));
  }
  // At theta_i = 60 deg the disk's spot spans twice the angle along the plane: its peak is lower.
  const Vec3 k1 = direction_from_spherical(degrees_to_radians(60.0), kPi);
  const Vec3 mirror{-k1.x, -k1.y, k1.z};
  CHECK(on_disk.evaluate(k1, mirror).value()[0] < 0.95 * on_sphere.evaluate(k1, mirror).value()[0]);
}

TEST_CASE("an isotropic material read through the response stays rotation invariant about the normal",
          "[response]") {
  MeasuredResponse response;
  response.disk_sigma = 0.03;
  const AsMeasuredBrdf read(std::make_shared<FittedBrdf>(ggx_plastic(0.04)), response);
  for (double theta_i_deg : {0.0, 30.0, 60.0}) {
    for (double theta_o_deg : {2.0, 30.0, 61.0}) {
      const double base = read.evaluate(direction_from_spherical(degrees_to_radians(theta_i_deg), kPi),
                                        direction_from_spherical(degrees_to_radians(theta_o_deg), 0.2))
                              .value()[0];
      for (double turn : {0.7, 2.1, 4.0}) {
        const double turned =
            read.evaluate(direction_from_spherical(degrees_to_radians(theta_i_deg), kPi + turn),
                          direction_from_spherical(degrees_to_radians(theta_o_deg), 0.2 + turn))
                .value()[0];
        CHECK(turned == Approx(base).epsilon(1e-9));
      }
    }
  }
}

TEST_CASE("the identity response reads the material itself; a smooth lobe is read almost unchanged",
          "[response]") {
  const auto material = std::make_shared<FittedBrdf>(ggx_plastic(0.5));
  const AsMeasuredBrdf identity(material, MeasuredResponse{});
  MeasuredResponse wide;
  wide.disk_sigma = 0.02;
  const AsMeasuredBrdf smooth(material, wide);
  for (double theta_o_deg : {0.0, 20.0, 45.0, 70.0}) {
    const Vec3 k1 = direction_from_spherical(degrees_to_radians(30.0), kPi);
    const Vec3 k2 = direction_from_spherical(degrees_to_radians(theta_o_deg), 0.0);
    const Rgb m = material->evaluate(k1, k2).value();
    CHECK(identity.evaluate(k1, k2).value()[1] == m[1]);
    CHECK(smooth.evaluate(k1, k2).value()[1] == Approx(m[1]).epsilon(5e-3));
  }
  MeasuredResponse too_wide;
  too_wide.disk_sigma = 0.2;
  CHECK_THROWS_AS(AsMeasuredBrdf(material, too_wide), InvalidArgument);
}

namespace {

/// A Mini-Diff-like scan of `truth`: theta_i 0, 20, 40, 60 at phi_i = 180 deg, theta_o 0-75 by
/// 1 deg, phi_o by 10 deg; the rows with theta_i above `max_theta_i_deg` marked missing.
BrdfTable fine_scan(const BrdfFunction& truth, double max_theta_i_deg) {
  BrdfTable table;
  table.isotropic = true;
  table.metadata["isotropy_declared"] = "yes";
  for (double ti : {0.0, 20.0, 40.0, 60.0}) {
    for (int io = 0; io <= 75; ++io) {
      for (int jo = 0; jo < 36; ++jo) {
        BrdfSample s;
        s.theta_i = degrees_to_radians(ti);
        s.phi_i = kPi;
        s.theta_o = degrees_to_radians(static_cast<double>(io));
        s.phi_o = degrees_to_radians(10.0 * jo);
        s.value = truth.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                 direction_from_spherical(s.theta_o, s.phi_o))
                      .value();
        s.missing = ti > max_theta_i_deg;
        table.samples.push_back(s);
      }
    }
  }
  return table;
}

/// RMS of the log ratio of `model` against `truth` over the rows of `table` at theta_i = 60 deg.
double incidence_60_log(const BrdfFunction& model, const BrdfFunction& truth, const BrdfTable& table) {
  double sum = 0.0;
  int n = 0;
  for (const BrdfSample& s : table.samples) {
    if (std::abs(s.theta_i - degrees_to_radians(60.0)) > 1e-9) continue;
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i), k2 = direction_from_spherical(s.theta_o, s.phi_o);
    const Rgb f = model.evaluate(k1, k2).value(), m = truth.evaluate(k1, k2).value();
    for (int c = 0; c < 3; ++c) {
      const double r = std::log((std::max(f[c], 0.0) + 1e-3) / (std::max(m[c], 0.0) + 1e-3));
      sum += r * r;
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

}  // namespace

TEST_CASE("a fit finds the spot a sharp lobe was read through and predicts an unseen incidence better for it",
          "[response][slow]") {
  // The truth: a GGX plastic of alpha 0.04 read through a spot of sigma 0.03 (a paint on a
  // lens-imaging instrument), fitted on theta_i <= 40 deg and predicted at 60 deg, where the
  // spot widens the peak twice as much in theta as at normal incidence.
  // Recorded through the Mini-Diff's calibrated lens too (instrument_lens_distortion): the
  // file below names one, and the fit reads a Mini-Diff's rows through its lens.
  MeasuredResponse spot;
  spot.disk_sigma = 0.03;
  spot.distortion = kMiniDiffDistortion;
  const auto material = std::make_shared<FittedBrdf>(ggx_plastic(0.04));
  const AsMeasuredBrdf truth(material, spot);
  BrdfTable table = fine_scan(truth, 40.0);
  // A file without an instrument's name: auto tries the tilt only (no spot, no lens).
  const FitResult unnamed = fit_brdf(table, FitOptions{});
  CHECK_FALSE(unnamed.parameters.response.blurred());
  CHECK_FALSE(unnamed.parameters.response.distorted());
  CHECK(unnamed.diagnostics.log_ratio.response_trials.empty());
  // The ASTM header of a Mini-Diff names it: auto tries the spot on the projected disk.
  table.metadata["astm.SYSTEM_NAME"] = "Mini-Diff V2";
  FitOptions with;
  const FitResult found = fit_brdf(table, with);
  CHECK(found.parameters.response.chart == SpotChart::disk);
  FitOptions without;
  without.measured_response = MeasuredResponseMode::off;
  const FitResult plain = fit_brdf(table, without);
  INFO(found.diagnostics.log_ratio.reason);
  CHECK(found.parameters.response.disk_sigma >= 0.02);
  CHECK(found.parameters.response.disk_sigma <= 0.04);
  CHECK(plain.parameters.response.identity());
  // The down-weighted report compares the samples as the fit read them: on this noise-free
  // truth none is far off the read fit, while the material alone is far off at the peak.
  INFO("down-weighted values " << found.diagnostics.log_ratio.down_weighted.values << " of "
                               << found.diagnostics.log_ratio.down_weighted.compared);
  CHECK(found.diagnostics.log_ratio.taken);
  CHECK(found.diagnostics.log_ratio.down_weighted.compared > 0);
  CHECK(found.diagnostics.log_ratio.down_weighted.values == 0);
  // `on` tries both charts whatever the file says; the disk still wins on this truth.
  table.metadata.erase("astm.SYSTEM_NAME");
  FitOptions on;
  on.measured_response = MeasuredResponseMode::on;
  const FitResult both = fit_brdf(table, on);
  CHECK(both.parameters.response.chart == SpotChart::disk);
  CHECK(both.diagnostics.log_ratio.response_trials.size() == 10);
  const BrdfTable full = fine_scan(truth, 90.0);
  const double with_log = incidence_60_log(*as_measured(found.parameters), truth, full);
  const double plain_log = incidence_60_log(*as_measured(plain.parameters), truth, full);
  INFO("theta_i = 60 deg log RMS: with the response " << with_log << ", without " << plain_log);
  CHECK(with_log < 0.8 * plain_log);
  // The material itself is sharper than what was read: its normal-incidence peak above the
  // read one, as the truth's is.
  const Vec3 normal{0.0, 0.0, 1.0};
  const double material_peak = FittedBrdf(found.parameters).evaluate(normal, normal).value()[1];
  const double read_peak = truth.evaluate(normal, normal).value()[1];
  CHECK(material_peak > 1.1 * read_peak);
}

TEST_CASE("a fit finds the tilt of a sample mounted off the axis and keeps the material upright", "[response][slow]") {
  // A GGX plastic whose normal is 0.29 deg off the instrument's axis: at normal incidence its
  // peak sits at theta_o = 0.57 deg, and one side of every ring near it reads brighter.
  MeasuredResponse tilt;
  tilt.tilt_x = 0.004;
  tilt.tilt_y = -0.003;
  const AsMeasuredBrdf truth(std::make_shared<FittedBrdf>(ggx_plastic(0.05)), tilt);
  const FitResult found = fit_brdf(fine_scan(truth, 90.0), FitOptions{});
  INFO(found.diagnostics.log_ratio.reason);
  CHECK(found.parameters.response.tilt_x == Approx(0.004).margin(5e-4));
  CHECK(found.parameters.response.tilt_y == Approx(-0.003).margin(5e-4));
  // The material is the untilted plastic: rotation invariant about its normal.
  const FittedBrdf material(found.parameters);
  const Vec3 k1 = direction_from_spherical(degrees_to_radians(30.0), kPi);
  const Vec3 k2 = direction_from_spherical(degrees_to_radians(31.0), 0.1);
  const double base = material.evaluate(k1, k2).value()[0];
  const double turned = material.evaluate(direction_from_spherical(degrees_to_radians(30.0), kPi + 1.3),
                                          direction_from_spherical(degrees_to_radians(31.0), 1.4))
                            .value()[0];
  CHECK(turned == Approx(base).epsilon(1e-9));
  // An upright sample's fit finds no tilt worth keeping (or one far below a mounting error's).
  const AsMeasuredBrdf upright(std::make_shared<FittedBrdf>(ggx_plastic(0.05)), MeasuredResponse{});
  const FitResult plain = fit_brdf(fine_scan(upright, 90.0), FitOptions{});
  CHECK(std::hypot(plain.parameters.response.tilt_x, plain.parameters.response.tilt_y) < 2e-4);
}

namespace {

/// `material` as an instrument whose response is `response` (its tilt and lens; no spot) reads
/// it: AsMeasuredBrdf's mapping for a truth that is not a FittedBrdf.
class ReadThrough final : public BrdfFunction {
 public:
  ReadThrough(const BrdfFunction& material, const MeasuredResponse& response)
      : material_(material), response_(response) {}
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override {
    return material_.evaluate(to_sample_frame(response_, k1),
                              to_sample_frame(response_, to_true_direction(response_, k2)));
  }

 private:
  const BrdfFunction& material_;
  MeasuredResponse response_;
};

}  // namespace

TEST_CASE("a lens-imaging instrument keeps a small tilt that any held-out gain shows; an unnamed table needs 3 %",
          "[response][slow]") {
  // A clear-coated paint with a second roughness scale (outside the model's family, so the
  // log-ratio stage replaces the pipeline's model) mounted 0.16 deg off the axis, recorded
  // through the Mini-Diff's lens with 15 % multiplicative noise. The tilt offsets the
  // normal-incidence rings, a few hundred of the scan's 11,000 rows, and gains less on the
  // held-out rows of the whole scan than the 3 % a table without an instrument's name asks for.
  // Named a Mini-Diff (a lens-imaging instrument: kLensTiltMargin) the fit keeps the tilt
  // whenever it predicts the held-out rows better.
  CoatedPaintParameters coat;
  coat.alpha = 0.06;
  coat.alpha_2 = 0.25;
  coat.second_weight = 0.2;
  const CoatedPaint paint(coat);
  MeasuredResponse mounting;
  mounting.tilt_x = -0.002;
  mounting.tilt_y = 0.002;
  mounting.distortion = kMiniDiffDistortion;
  const ReadThrough truth(paint, mounting);
  BrdfTable table = fine_scan(truth, 90.0);
  std::uint64_t state = 0x9e3779b97f4a7c15ULL;
  auto uniform = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (BrdfSample& s : table.samples) {
    for (int c = 0; c < 3; ++c) {
      // Box-Muller: a normal deviate of standard deviation 0.15 in the log of the value.
      const double u1 = std::max(uniform(), 1e-12), u2 = uniform();
      s.value[c] *= std::exp(0.15 * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2));
    }
  }
  table.metadata["astm.SYSTEM_NAME"] = "Mini-Diff V2";
  const FitResult named = fit_brdf(table, FitOptions{});
  INFO("named: " << named.diagnostics.log_ratio.reason);
  table.metadata.erase("astm.SYSTEM_NAME");
  const FitResult unnamed = fit_brdf(table, FitOptions{});
  INFO("unnamed: " << unnamed.diagnostics.log_ratio.reason);
  REQUIRE(named.diagnostics.log_ratio.taken);
  REQUIRE(unnamed.diagnostics.log_ratio.taken);
  CHECK_FALSE(unnamed.parameters.response.tilted());
  REQUIRE(named.parameters.response.tilted());
  // The kept tilt points the mounting's way and has its size (the noise and the coat, which
  // the model does not draw, pull it by a few hundredths of a degree).
  const MeasuredResponse& kept = named.parameters.response;
  const double turn = std::remainder(std::atan2(kept.tilt_y, kept.tilt_x) - std::atan2(0.002, -0.002), 2.0 * kPi);
  CHECK(std::abs(turn) < degrees_to_radians(20.0));
  CHECK(std::hypot(kept.tilt_x, kept.tilt_y) == Approx(std::hypot(0.002, 0.002)).epsilon(0.25));
  CHECK(named.diagnostics.log_ratio.tilt_holdout_log > 0.0);
}

TEST_CASE("the lens's distortion moves a recorded direction inwards by r^5, keeps its azimuth and vanishes on the axis",
          "[response]") {
  MeasuredResponse lens;
  lens.distortion = 0.03;
  for (double theta_deg : {0.0, 10.0, 40.0, 62.0, 89.0}) {
    for (double phi : {0.0, 1.1, 4.0}) {
      const Vec3 recorded = direction_from_spherical(degrees_to_radians(theta_deg), phi);
      const Vec3 t = to_true_direction(lens, recorded);
      const double r = std::hypot(recorded.x, recorded.y);
      CHECK(t.length() == Approx(1.0).epsilon(1e-12));
      CHECK(std::hypot(t.x, t.y) == Approx(r * (1.0 - 0.03 * std::pow(r, 4.0))).margin(1e-12));
      if (r > 1e-9) CHECK(std::atan2(t.y, t.x) == Approx(std::atan2(recorded.y, recorded.x)).margin(1e-12));
      CHECK(to_true_direction(MeasuredResponse{}, recorded).x == recorded.x);
    }
  }
  // kappa 0.019 (the Mini-Diff's calibration) takes a direction recorded at 61.1 deg to 60 deg
  // and one recorded at 40.2 deg to 40.04 deg.
  MeasuredResponse mini;
  mini.distortion = instrument_lens_distortion("Mini-Diff V2");
  CHECK(mini.distortion == kMiniDiffDistortion);
  CHECK(instrument_lens_distortion("Cornell/Kodak gonioreflectometer") == 0.0);
  const auto theta_of = [&](double recorded_deg) {
    return radians_to_degrees(std::acos(to_true_direction(mini, direction_from_spherical(degrees_to_radians(recorded_deg), 0.0)).z));
  };
  CHECK(theta_of(61.1) == Approx(60.0).margin(0.1));
  CHECK(theta_of(40.2) == Approx(40.04).margin(0.01));
  CHECK(theta_of(10.0) == Approx(10.0).margin(0.001));
  // The material read through the lens alone is the material at the corrected direction.
  const auto material = std::make_shared<FittedBrdf>(ggx_plastic(0.05));
  const AsMeasuredBrdf read(material, lens);
  const Vec3 k1 = direction_from_spherical(degrees_to_radians(60.0), kPi);
  const Vec3 k2 = direction_from_spherical(degrees_to_radians(62.0), 0.0);
  CHECK(read.evaluate(k1, k2).value()[1] == Approx(material->evaluate(k1, to_true_direction(lens, k2)).value()[1]).epsilon(1e-12));
  CHECK_FALSE(lens.identity());
  CHECK(lens.distorted());
  // A negative kappa at its bound takes a grazing direction to the horizon, never past it.
  MeasuredResponse outwards;
  outwards.distortion = -kMaxDistortion;
  for (double theta_deg : {80.0, 85.0, 89.9, 90.0}) {
    const Vec3 t = to_true_direction(outwards, direction_from_spherical(degrees_to_radians(theta_deg), 0.7));
    CHECK(t.length() == Approx(1.0).epsilon(1e-12));
    CHECK(t.z >= 0.0);
  }
}

TEST_CASE("a fit finds the lens distortion a sharp lobe was recorded through, and reads a perfect lens as one",
          "[response][slow]") {
  // A GGX plastic of alpha 0.05 recorded through a lens of kappa 0.04: its 60 deg peak lies at
  // theta_o = 62.3 deg in the file, its 40 deg one at 40.5 deg.
  MeasuredResponse lens;
  lens.distortion = 0.04;
  const AsMeasuredBrdf truth(std::make_shared<FittedBrdf>(ggx_plastic(0.05)), lens);
  BrdfTable table = fine_scan(truth, 90.0);
  // Named a Mini-Diff: read through its calibration (0.019) unless the rows ask for another.
  table.metadata["astm.SYSTEM_NAME"] = "Mini-Diff V2";
  const FitResult found = fit_brdf(table, FitOptions{});
  INFO(found.diagnostics.log_ratio.reason);
  CHECK(found.parameters.response.distortion == Approx(0.04).margin(0.005));
  CHECK(found.diagnostics.log_ratio.distortion_trials.size() >= 7);
  // The material's own peak at 60 deg incidence is at the mirror direction (the lens is kept
  // apart from it): above its values 2.3 deg to either side, all three the truth's material's;
  // read through the lens, the peak is where the file has it.
  const FittedBrdf material(found.parameters);
  const Vec3 k1 = direction_from_spherical(degrees_to_radians(60.0), kPi);
  const auto at = [&](const BrdfFunction& f, double theta_deg) {
    return f.evaluate(k1, direction_from_spherical(degrees_to_radians(theta_deg), 0.0)).value()[1];
  };
  CHECK(at(material, 60.0) > at(material, 62.3));
  CHECK(at(material, 60.0) > at(material, 57.7));
  const FittedBrdf plastic(ggx_plastic(0.05));
  for (double theta_deg : {57.7, 60.0, 62.3}) CHECK(at(material, theta_deg) == Approx(at(plastic, theta_deg)).epsilon(0.02));
  const auto read = as_measured(found.parameters);
  CHECK(at(*read, 62.3) > at(*read, 60.0));
  // The same material recorded through a perfect lens, named a Mini-Diff: the rows ask for no
  // distortion and get (nearly) none.
  const AsMeasuredBrdf perfect(std::make_shared<FittedBrdf>(ggx_plastic(0.05)), MeasuredResponse{});
  BrdfTable straight = fine_scan(perfect, 90.0);
  straight.metadata["astm.SYSTEM_NAME"] = "Mini-Diff V2";
  const FitResult plain = fit_brdf(straight, FitOptions{});
  INFO(plain.diagnostics.log_ratio.reason);
  CHECK(std::abs(plain.parameters.response.distortion) < 0.006);
  // `--lens recorded` reads even a Mini-Diff as recorded.
  FitOptions recorded;
  recorded.lens = LensMode::recorded;
  const FitResult as_recorded = fit_brdf(table, recorded);
  CHECK(as_recorded.parameters.response.distortion == 0.0);
  CHECK(as_recorded.diagnostics.log_ratio.distortion_trials.empty());
  // An unnamed file is read as recorded (no lens is assumed) unless the lens is asked for.
  table.metadata.erase("astm.SYSTEM_NAME");
  const FitResult unnamed = fit_brdf(table, FitOptions{});
  CHECK(unnamed.parameters.response.distortion == 0.0);
  CHECK(unnamed.diagnostics.log_ratio.distortion_trials.empty());
  FitOptions fitted;
  fitted.lens = LensMode::fitted;
  const FitResult own = fit_brdf(table, fitted);
  INFO(own.diagnostics.log_ratio.reason);
  CHECK(own.parameters.response.distortion == Approx(0.04).margin(0.005));
}
