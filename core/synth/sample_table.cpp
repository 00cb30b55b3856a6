#include "synth/sample_table.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "formats/number_text.h"
#include "math/errors.h"

namespace brdfmap {
namespace {

/// Uniform double in [0, 1) from the top 53 bits of one 64-bit draw. Written out (instead of
/// std::uniform_real_distribution) so the stream is identical on every standard library.
double next_uniform(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * (1.0 / 9007199254740992.0);
}

/// Standard normal by Box-Muller from two uniforms (the cosine branch only, so every normal
/// costs exactly two draws and the pattern is fixed).
double next_normal(std::mt19937_64& engine) {
  const double u1 = next_uniform(engine);
  const double u2 = next_uniform(engine);
  // u1 == 0 would give log(0) = -inf; 1 - u1 lies in (0, 1].
  const double radius = std::sqrt(-2.0 * std::log(1.0 - u1));
  return radius * std::cos(kTwoPi * u2);
}

bool in_gap(double phi, const AzimuthGap& gap) {
  const double phi_deg = radians_to_degrees(wrap_angle(phi));
  const double begin = radians_to_degrees(wrap_angle(degrees_to_radians(gap.begin_deg)));
  const double end = radians_to_degrees(wrap_angle(degrees_to_radians(gap.end_deg)));
  if (begin <= end) return phi_deg >= begin && phi_deg < end;
  // The gap wraps through 0 deg.
  return phi_deg >= begin || phi_deg < end;
}

void validate(const MissingMask& mask, const NoiseOptions& noise) {
  if (!std::isfinite(mask.theta_cutoff_deg)) {
    throw InvalidArgument("missing mask: theta_cutoff_deg must be finite (negative = off)");
  }
  if (!(mask.dropout_fraction >= 0.0 && mask.dropout_fraction <= 1.0)) {
    throw InvalidArgument("missing mask: dropout_fraction must lie in [0, 1], got " +
                          std::to_string(mask.dropout_fraction));
  }
  for (std::size_t g = 0; g < mask.azimuth_gaps.size(); ++g) {
    const AzimuthGap& gap = mask.azimuth_gaps[g];
    if (!std::isfinite(gap.begin_deg) || !std::isfinite(gap.end_deg)) {
      throw InvalidArgument("missing mask: azimuth gap " + std::to_string(g) +
                            " needs finite begin and end (degrees)");
    }
  }
  if (!(noise.relative_sigma >= 0.0) || !std::isfinite(noise.relative_sigma)) {
    throw InvalidArgument("noise: relative_sigma must be a finite number >= 0");
  }
  if (!(noise.additive_sigma >= 0.0) || !std::isfinite(noise.additive_sigma)) {
    throw InvalidArgument("noise: additive_sigma must be a finite number >= 0");
  }
}

std::string format_number(double value) { return format_shortest(value); }

}  // namespace

std::vector<double> make_axis_radians(double step_deg, double max_deg, bool exclude_max) {
  std::vector<double> axis;
  // A relative tolerance so that e.g. 75 / 15 = 5 is reached despite rounding.
  const double tolerance = 1e-9 * step_deg;
  for (int i = 0;; ++i) {
    const double degrees = i * step_deg;
    if (exclude_max ? degrees >= max_deg - tolerance : degrees > max_deg + tolerance) break;
    axis.push_back(degrees_to_radians(degrees));
  }
  return axis;
}

SynthGrid SynthGrid::utia() { return regular(15.0, 75.0, 7.5); }

SynthGrid SynthGrid::dense() { return regular(5.0, 85.0, 15.0); }

SynthGrid SynthGrid::regular(double theta_step_deg, double theta_max_deg, double phi_step_deg) {
  if (!(theta_step_deg > 0.0) || !std::isfinite(theta_step_deg)) {
    throw InvalidArgument("synthetic grid: theta step must be a positive number of degrees");
  }
  if (!(phi_step_deg > 0.0 && phi_step_deg <= 360.0)) {
    throw InvalidArgument("synthetic grid: phi step must lie in (0, 360] degrees");
  }
  if (!(theta_max_deg >= 0.0 && theta_max_deg <= 90.0)) {
    throw InvalidArgument("synthetic grid: theta max must lie in [0, 90] degrees");
  }
  RegularGrid grid;
  grid.theta_i = make_axis_radians(theta_step_deg, theta_max_deg, false);
  grid.phi_i = make_axis_radians(phi_step_deg, 360.0, true);
  grid.theta_o = grid.theta_i;
  grid.phi_o = grid.phi_i;
  // Why a cap: 4-D grids grow fast; 50 million pairs is about 3 GB of samples.
  if (grid.size() > 50'000'000) {
    throw InvalidArgument("synthetic grid: " + std::to_string(grid.size()) +
                          " direction pairs is too many (limit 50,000,000); use larger steps");
  }
  SynthGrid result;
  result.regular_grid = std::move(grid);
  return result;
}

SynthGrid SynthGrid::scattered(std::vector<DirectionPair> pairs) {
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    DirectionPair& pair = pairs[p];
    for (double theta : {pair.theta_i, pair.theta_o}) {
      if (!(theta >= 0.0 && theta <= kHalfPi)) {
        throw InvalidArgument("synthetic pairs: pair " + std::to_string(p) +
                              " has theta outside [0, pi/2]");
      }
    }
    if (!std::isfinite(pair.phi_i) || !std::isfinite(pair.phi_o)) {
      throw InvalidArgument("synthetic pairs: pair " + std::to_string(p) + " has a non-finite phi");
    }
    pair.phi_i = wrap_angle(pair.phi_i);
    pair.phi_o = wrap_angle(pair.phi_o);
  }
  SynthGrid result;
  result.pairs = std::move(pairs);
  return result;
}

SynthGrid SynthGrid::instrument(const std::vector<double>& incidence_deg,
                                const std::vector<double>& phi_i_deg, double theta_o_step_deg,
                                double phi_o_step_deg, double theta_o_max_deg) {
  const std::string where = "instrument layout: ";
  if (incidence_deg.empty()) throw InvalidArgument(where + "incidence_deg is empty");
  if (phi_i_deg.empty()) throw InvalidArgument(where + "phi_i_deg is empty");
  std::vector<double> theta_i;
  for (std::size_t i = 0; i < incidence_deg.size(); ++i) {
    const double t = incidence_deg[i];
    if (!(t >= 0.0 && t <= 90.0)) {
      throw InvalidArgument(where + "incidence_deg[" + std::to_string(i) + "] = " +
                            format_number(t) + " is outside [0, 90] degrees");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (incidence_deg[j] == t) {
        throw InvalidArgument(where + "incidence_deg lists " + format_number(t) + " twice");
      }
    }
    theta_i.push_back(degrees_to_radians(t));
  }
  std::vector<double> phi_i;
  for (std::size_t i = 0; i < phi_i_deg.size(); ++i) {
    const double p = phi_i_deg[i];
    if (!(p >= -360.0 && p <= 360.0)) {
      throw InvalidArgument(where + "phi_i_deg[" + std::to_string(i) + "] = " + format_number(p) +
                            " is outside [-360, 360] degrees");
    }
    const double wrapped = wrap_angle(degrees_to_radians(p));
    for (std::size_t j = 0; j < phi_i.size(); ++j) {
      if (phi_i[j] == wrapped) {
        throw InvalidArgument(where + "phi_i_deg lists " + format_number(p) +
                              " twice (after wrapping into [0, 360))");
      }
    }
    phi_i.push_back(wrapped);
  }
  if (!(theta_o_step_deg > 0.0 && theta_o_step_deg <= 90.0)) {
    throw InvalidArgument(where + "theta_o_step_deg = " + format_number(theta_o_step_deg) +
                          " must lie in (0, 90] degrees");
  }
  if (!(phi_o_step_deg > 0.0 && phi_o_step_deg <= 360.0)) {
    throw InvalidArgument(where + "phi_o_step_deg = " + format_number(phi_o_step_deg) +
                          " must lie in (0, 360] degrees");
  }
  if (!(theta_o_max_deg >= 0.0 && theta_o_max_deg <= 90.0)) {
    throw InvalidArgument(where + "theta_o_max_deg = " + format_number(theta_o_max_deg) +
                          " must lie in [0, 90] degrees");
  }
  // theta_o = 0 is a single direction: it is listed once per incidence, not once per phi_o.
  std::vector<double> theta_o = make_axis_radians(theta_o_step_deg, theta_o_max_deg, false);
  const std::vector<double> phi_o = make_axis_radians(phi_o_step_deg, 360.0, true);
  const std::size_t per_incidence = 1 + (theta_o.size() - 1) * phi_o.size();
  const std::size_t total = theta_i.size() * phi_i.size() * per_incidence;
  // The same cap as regular(): 50 million pairs is about 3 GB of samples.
  if (total > 50'000'000) {
    throw InvalidArgument(where + std::to_string(total) +
                          " direction pairs is too many (limit 50,000,000); use larger steps");
  }
  SynthGrid result;
  result.pairs.reserve(total);
  for (double ti : theta_i) {
    for (double pi : phi_i) {
      result.pairs.push_back({ti, pi, 0.0, 0.0});
      for (std::size_t t = 1; t < theta_o.size(); ++t) {
        for (double po : phi_o) result.pairs.push_back({ti, pi, theta_o[t], po});
      }
    }
  }
  return result;
}

BrdfTable sample_table(const BrdfFunction& function, const SynthGrid& grid, const MissingMask& mask,
                       const NoiseOptions& noise, std::uint64_t seed) {
  validate(mask, noise);
  BrdfTable table;
  table.channel_count = 3;
  if (grid.regular_grid) {
    table.samples = regular_grid_samples(*grid.regular_grid);
    table.grid = *grid.regular_grid;
  } else {
    table.samples.reserve(grid.pairs.size());
    for (const DirectionPair& pair : grid.pairs) {
      BrdfSample s;
      s.theta_i = pair.theta_i;
      s.phi_i = pair.phi_i;
      s.theta_o = pair.theta_o;
      s.phi_o = pair.phi_o;
      table.samples.push_back(s);
    }
  }

  std::mt19937_64 engine(seed);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool cutoff_on = mask.theta_cutoff_deg >= 0.0;
  const double cutoff = degrees_to_radians(mask.theta_cutoff_deg);
  for (BrdfSample& s : table.samples) {
    // Fixed draw pattern per sample (see the header): 1 uniform + 3 + 3 normals.
    const double dropout_draw = next_uniform(engine);
    double relative_z[3];
    double additive_z[3];
    for (double& z : relative_z) z = next_normal(engine);
    for (double& z : additive_z) z = next_normal(engine);

    bool missing = false;
    if (cutoff_on && (s.theta_i > cutoff || s.theta_o > cutoff)) missing = true;
    for (const AzimuthGap& gap : mask.azimuth_gaps) {
      const bool hit_i = gap.target != GapTarget::outgoing && in_gap(s.phi_i, gap);
      const bool hit_o = gap.target != GapTarget::incident && in_gap(s.phi_o, gap);
      if (hit_i || hit_o) missing = true;
    }
    if (dropout_draw < mask.dropout_fraction) missing = true;

    std::optional<Rgb> value;
    if (!missing) {
      value = function.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                direction_from_spherical(s.theta_o, s.phi_o));
    }
    if (!value) {
      s.missing = true;
      s.value = {nan, nan, nan};
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      // Why the clamp: multiplicative noise models a gain error, which cannot flip the sign;
      // negatives come only from the additive (dark-current) term.
      const double gain = std::max(0.0, 1.0 + noise.relative_sigma * relative_z[c]);
      s.value[c] = (*value)[c] * gain + noise.additive_sigma * additive_z[c];
    }
  }

  table.metadata["source_format"] = "synthetic";
  table.metadata["seed"] = std::to_string(seed);
  if (cutoff_on) table.metadata["theta_cutoff_deg"] = format_number(mask.theta_cutoff_deg);
  if (!mask.azimuth_gaps.empty()) {
    std::string gaps;
    for (const AzimuthGap& gap : mask.azimuth_gaps) {
      if (!gaps.empty()) gaps += ";";
      gaps += format_number(gap.begin_deg) + "," + format_number(gap.end_deg);
    }
    table.metadata["azimuth_gaps_deg"] = gaps;
  }
  if (mask.dropout_fraction > 0.0) {
    table.metadata["dropout_fraction"] = format_number(mask.dropout_fraction);
  }
  if (noise.relative_sigma > 0.0)
    table.metadata["noise_relative_sigma"] = format_number(noise.relative_sigma);
  if (noise.additive_sigma > 0.0)
    table.metadata["noise_additive_sigma"] = format_number(noise.additive_sigma);
  return table;
}

}  // namespace brdfmap
