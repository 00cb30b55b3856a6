#include "formats/rgl_format.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "formats/pointer_file.h"
#include "formats/spectral_to_rgb.h"
#include "formats/tensor_file.h"
#include "math/errors.h"

namespace brdfmap {
namespace {

/// Checks a field's presence, type and rank; returns it.
const TensorField& require(const TensorFields& fields, const std::string& source,
                           const std::string& name, TensorType type, std::size_t rank) {
  const auto it = fields.find(name);
  if (it == fields.end()) {
    throw FormatError(source + ": RGL .bsdf field '" + name + "' is missing (the renderers "
                      "need description, theta_i, phi_i, ndf, sigma, vndf, luminance, "
                      "rgb or spectra + wavelengths, jacobian)");
  }
  if (it->second.type != type || it->second.shape.size() != rank) {
    throw FormatError(source + ": RGL .bsdf field '" + name + "' must be " +
                      (type == TensorType::uint8 ? "uint8" : "float32") + " of rank " +
                      std::to_string(rank) + ", got type " +
                      std::to_string(static_cast<int>(it->second.type)) + " of rank " +
                      std::to_string(it->second.shape.size()));
  }
  return it->second;
}

/// The values of a float32 field, each finite (and >= 0 when `non_negative`).
std::vector<double> finite_values(const TensorField& field, const std::string& source,
                                  const std::string& name, bool non_negative) {
  std::vector<double> out(field.element_count());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = field.value(i);
    if (!std::isfinite(out[i]) || (non_negative && out[i] < 0.0)) {
      throw FormatError(source + ": RGL .bsdf field '" + name + "' element " +
                        std::to_string(i) + " is " + std::to_string(out[i]) + ", expected a " +
                        (non_negative ? "finite value >= 0" : "finite value"));
    }
  }
  return out;
}

void require_increasing(const std::vector<double>& nodes, const std::string& source,
                        const std::string& name) {
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    if (!(nodes[i] > nodes[i - 1])) {
      throw FormatError(source + ": RGL .bsdf field '" + name + "' must be strictly "
                        "increasing (element " + std::to_string(i) + ")");
    }
  }
}

void require_shape(bool ok, const std::string& source, const std::string& name,
                   const std::string& expected) {
  if (!ok) throw FormatError(source + ": RGL .bsdf field '" + name + "' must have shape " + expected);
}

/// A 2-D field [ny, nx] as an unparameterised grid (ndf, sigma).
ParametricWarp2D plain_grid(const TensorFields& fields, const std::string& source,
                            const std::string& name) {
  const TensorField& field = require(fields, source, name, TensorType::float32, 2);
  require_shape(field.shape[0] >= 2 && field.shape[1] >= 2, source, name, "[>= 2, >= 2]");
  return ParametricWarp2D(finite_values(field, source, name, true), field.shape[1],
                          field.shape[0], {}, false, false);
}

/// Sets the channel parameter (and the spectral weights) and returns the value field.
const TensorField& value_field(const TensorFields& fields, const std::string& source,
                               RglMaterial& material) {
  if (!fields.count("wavelengths")) {
    material.channel_parameter = {0.0, 1.0, 2.0};
    return require(fields, source, "rgb", TensorType::float32, 5);
  }
  const TensorField& lambda = require(fields, source, "wavelengths", TensorType::float32, 1);
  material.wavelengths = finite_values(lambda, source, "wavelengths", true);
  require_increasing(material.wavelengths, source, "wavelengths");
  material.channel_parameter = material.wavelengths;
  std::vector<double> kept;
  for (double nm : material.wavelengths) {
    if (nm >= kSpectralMinNm && nm <= kSpectralMaxNm) kept.push_back(nm);
  }
  if (kept.empty()) {
    throw FormatError(source + ": RGL .bsdf field 'wavelengths' has no band within 360-830 nm "
                      "to reduce to RGB");
  }
  const SpectralWeights weights = spectral_to_rgb_weights(kept);
  material.rgb_weights.assign(3, std::vector<double>(material.wavelengths.size(), 0.0));
  for (std::size_t k = 0, j = 0; k < material.wavelengths.size(); ++k) {
    const double nm = material.wavelengths[k];
    if (nm < kSpectralMinNm || nm > kSpectralMaxNm) continue;
    for (int c = 0; c < 3; ++c) material.rgb_weights[c][k] = weights.weights[c][j];
    ++j;
  }
  return require(fields, source, "spectra", TensorType::float32, 5);
}

/// Folds directions into the stored domain of a reduced anisotropic file (Mitsuba's rule).
void fold(int reduction, Vec3& k_i, Vec3& k_o) {
  if (reduction < 2) return;
  const double sy = k_i.y, sx = reduction == 4 ? k_i.x : sy;
  // Mitsuba's mulsign_neg: negate v unless s carries a sign bit.
  const auto flip = [](double v, double s) { return std::signbit(s) ? v : -v; };
  k_i.x = flip(k_i.x, sx);
  k_i.y = flip(k_i.y, sy);
  k_o.x = flip(k_o.x, sx);
  k_o.y = flip(k_o.y, sy);
}

/// The elevation of a unit vector, accurate near the pole (as both renderers compute it).
double elevation(const Vec3& d) {
  const double distance = std::sqrt(d.x * d.x + d.y * d.y + (d.z - 1.0) * (d.z - 1.0));
  return 2.0 * std::asin(std::min(1.0, 0.5 * distance));
}

}  // namespace

double rgl_u_from_theta(double theta) { return std::sqrt(std::max(0.0, theta) * (2.0 / kPi)); }
double rgl_u_from_phi(double phi) { return (phi + kPi) / kTwoPi; }
double rgl_theta_from_u(double u) { return u * u * kHalfPi; }
double rgl_phi_from_u(double u) { return (2.0 * u - 1.0) * kPi; }

double RglMaterial::node_value(std::size_t i_phi, std::size_t i_theta, std::size_t channel,
                               std::size_t ix, std::size_t iy) const {
  const std::size_t channels = channel_parameter.size();
  return stored_values[(((i_phi * theta_i.size() + i_theta) * channels + channel) * ny + iy) *
                           nx + ix];
}

RglMaterial parse_rgl_material(std::string_view data, const std::string& source_name) {
  reject_pointer_file(data, source_name);
  const TensorFields fields = parse_tensor_file(data, source_name);
  RglMaterial material;
  const TensorField& description =
      require(fields, source_name, "description", TensorType::uint8, 1);
  material.description = std::string(description.data);
  const TensorField& theta = require(fields, source_name, "theta_i", TensorType::float32, 1);
  const TensorField& phi = require(fields, source_name, "phi_i", TensorType::float32, 1);
  material.theta_i = finite_values(theta, source_name, "theta_i", true);
  material.phi_i = finite_values(phi, source_name, "phi_i", false);
  require_increasing(material.theta_i, source_name, "theta_i");
  require_increasing(material.phi_i, source_name, "phi_i");
  if (material.theta_i.back() > kHalfPi + 1e-5) {
    throw FormatError(source_name + ": RGL .bsdf field 'theta_i' goes past pi/2");
  }
  const std::size_t n_phi = material.phi_i.size(), n_theta = material.theta_i.size();
  material.isotropic = n_phi <= 2;
  if (!material.isotropic) {
    const double span = material.phi_i.back() - material.phi_i.front();
    material.reduction = static_cast<int>(std::lround(kTwoPi / span));
    if (material.reduction != 1 && material.reduction != 2 && material.reduction != 4) {
      throw FormatError(source_name + ": RGL .bsdf field 'phi_i' spans " +
                        std::to_string(span) + " rad, expected 2 pi, pi or pi/2");
    }
  }
  const TensorField& jacobian = require(fields, source_name, "jacobian", TensorType::uint8, 1);
  require_shape(jacobian.shape[0] == 1, source_name, "jacobian", "[1]");
  material.jacobian = jacobian.value(0) != 0.0;
  material.ndf = plain_grid(fields, source_name, "ndf");
  material.sigma = plain_grid(fields, source_name, "sigma");

  const std::vector<std::vector<double>> incidence{material.phi_i, material.theta_i};
  const auto conditional = [&](const std::string& name) {
    const TensorField& field = require(fields, source_name, name, TensorType::float32, 4);
    require_shape(field.shape[0] == n_phi && field.shape[1] == n_theta && field.shape[2] >= 2 &&
                      field.shape[3] >= 2,
                  source_name, name, "[n_phi_i, n_theta_i, >= 2, >= 2]");
    return ParametricWarp2D(finite_values(field, source_name, name, true), field.shape[3],
                            field.shape[2], incidence, true, true);
  };
  material.vndf = conditional("vndf");
  material.luminance = conditional("luminance");

  const TensorField& values = value_field(fields, source_name, material);
  const std::string values_name = material.wavelengths.empty() ? "rgb" : "spectra";
  require_shape(values.shape[0] == n_phi && values.shape[1] == n_theta &&
                    values.shape[2] == material.channel_parameter.size() &&
                    values.shape[3] >= 2 && values.shape[4] >= 2,
                source_name, values_name, "[n_phi_i, n_theta_i, channels, >= 2, >= 2]");
  // Why: Mitsuba 3's and pbrt-v4's loaders refuse a value grid that is not square, or a
  // luminance grid of another size ("Invalid file structure").
  const TensorField& luminance = require(fields, source_name, "luminance", TensorType::float32, 4);
  require_shape(values.shape[3] == values.shape[4] && luminance.shape[2] == values.shape[3] &&
                    luminance.shape[3] == values.shape[4],
                source_name, values_name,
                "[n_phi_i, n_theta_i, channels, n, n] with 'luminance' [n_phi_i, n_theta_i, n, n] "
                "(a square grid, as Mitsuba 3 and pbrt-v4 require)");
  material.nx = values.shape[4];
  material.ny = values.shape[3];
  material.stored_values = finite_values(values, source_name, values_name, false);
  material.values = ParametricWarp2D(material.stored_values, material.nx, material.ny,
                                     {material.phi_i, material.theta_i, material.channel_parameter},
                                     false, false);
  return material;
}

Rgb RglMaterial::evaluate(const Vec3& k_i_in, const Vec3& k_o_in) const {
  Vec3 k_i = k_i_in.normalized(), k_o = k_o_in.normalized();
  if (k_i.z <= 0.0 || k_o.z <= 0.0) return {0.0, 0.0, 0.0};
  fold(reduction, k_i, k_o);
  const Vec3 m = (k_i + k_o).normalized();
  const double theta_in = elevation(k_i), phi_in = std::atan2(k_i.y, k_i.x);
  const double theta_m = elevation(m), phi_m = std::atan2(m.y, m.x);
  const UnitPoint u_i{rgl_u_from_theta(theta_in), rgl_u_from_phi(phi_in)};
  UnitPoint u_m{rgl_u_from_theta(theta_m), rgl_u_from_phi(isotropic ? phi_m - phi_in : phi_m)};
  u_m[1] -= std::floor(u_m[1]);
  const std::vector<double> incidence{phi_in, theta_in};
  const UnitPoint s = vndf.invert(u_m, incidence).first;
  const double factor = jacobian ? ndf.eval(u_m, {}) / (4.0 * sigma.eval(u_i, {})) : 1.0;
  std::vector<double> channel(channel_parameter.size());
  for (std::size_t c = 0; c < channel.size(); ++c) {
    channel[c] = values.eval(s, {phi_in, theta_in, channel_parameter[c]}) * factor / k_o.z;
  }
  Rgb out{0.0, 0.0, 0.0};
  for (int c = 0; c < 3; ++c) {
    if (rgb_weights.empty()) {
      out[c] = channel[c];
    } else {
      for (std::size_t k = 0; k < channel.size(); ++k) out[c] += rgb_weights[c][k] * channel[k];
    }
    out[c] = std::max(0.0, out[c]);
  }
  return out;
}

BrdfTable read_rgl_table(std::string_view data, const std::string& source_name) {
  const RglMaterial material = parse_rgl_material(data, source_name);
  BrdfTable table;
  table.channel_count = 3;
  const std::size_t channels = material.channel_parameter.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t below_horizon = 0, padded = 0;
  for (std::size_t p = 0; p < material.phi_i.size(); ++p) {
    for (std::size_t t = 0; t < material.theta_i.size(); ++t) {
      bool copy = t > 0;
      for (std::size_t c = 0; c < channels && copy; ++c) {
        for (std::size_t i = 0; i < material.nx * material.ny && copy; ++i) {
          copy = material.node_value(p, t, c, i % material.nx, i / material.nx) ==
                 material.node_value(p, t - 1, c, i % material.nx, i / material.nx);
        }
      }
      if (copy) ++padded;
      const double theta_in = material.theta_i[t], phi_in = material.phi_i[p];
      const Vec3 k_i = direction_from_spherical(theta_in, phi_in);
      const std::vector<double> incidence{phi_in, theta_in};
      const UnitPoint u_i{rgl_u_from_theta(theta_in), rgl_u_from_phi(phi_in)};
      for (std::size_t iy = 0; iy < material.ny; ++iy) {
        for (std::size_t ix = 0; ix < material.nx; ++ix) {
          const UnitPoint s{static_cast<double>(ix) / (material.nx - 1),
                            static_cast<double>(iy) / (material.ny - 1)};
          const UnitPoint u_m = material.vndf.sample(s, incidence).first;
          const double phi_m =
              rgl_phi_from_u(u_m[1]) + (material.isotropic ? phi_in : 0.0);
          const Vec3 m = direction_from_spherical(rgl_theta_from_u(u_m[0]), phi_m);
          const Vec3 k_o = m * (2.0 * k_i.dot(m)) - k_i;
          // Why the margin: at the horizon cos theta_o divides the value.
          if (k_o.z <= 1e-6) {
            ++below_horizon;
            continue;
          }
          const double factor =
              material.jacobian
                  ? material.ndf.eval(u_m, {}) / (4.0 * material.sigma.eval(u_i, {}))
                  : 1.0;
          Rgb value{0.0, 0.0, 0.0};
          for (std::size_t c = 0; c < channels; ++c) {
            const double f = material.node_value(p, t, c, ix, iy) * factor / k_o.z;
            if (material.rgb_weights.empty()) {
              value[c] = f;
            } else {
              for (int r = 0; r < 3; ++r) value[r] += material.rgb_weights[r][c] * f;
            }
          }
          // Why: the fields are finite one by one, but ndf / sigma (sigma 0) or their product
          // with a large value can leave the double range; such a file has no usable value.
          if (!copy && !(std::isfinite(value[0]) && std::isfinite(value[1]) && std::isfinite(value[2]))) {
            throw FormatError(source_name + ": RGL .bsdf value at theta_i " + std::to_string(theta_in) +
                              " rad, phi_i " + std::to_string(phi_in) + " rad, node (" + std::to_string(ix) +
                              ", " + std::to_string(iy) +
                              ") is not finite (a zero 'sigma' or values past the double range)");
          }
          const Spherical out = spherical_from_direction(k_o);
          BrdfSample sample;
          sample.theta_i = theta_in;
          sample.phi_i = wrap_angle(phi_in);
          sample.theta_o = out.theta;
          sample.phi_o = out.phi;
          sample.value = copy ? Rgb{nan, nan, nan} : value;
          sample.missing = copy;
          table.samples.push_back(sample);
        }
      }
    }
  }
  table.isotropic = material.isotropic;
  table.metadata["source_format"] = "rgl";
  table.metadata["source_file"] = source_name;
  if (!material.description.empty()) table.metadata["description"] = material.description;
  table.metadata["rgl_grid"] = std::to_string(material.phi_i.size()) + " phi_i x " +
                               std::to_string(material.theta_i.size()) + " theta_i x " +
                               std::to_string(material.ny) + " x " + std::to_string(material.nx);
  table.metadata["below_horizon_nodes"] = std::to_string(below_horizon);
  table.metadata["padded_theta_i_slices"] = std::to_string(padded);
  if (table.samples.empty()) {
    throw FormatError(source_name + ": RGL .bsdf file has no node above the horizon");
  }
  return table;
}

}  // namespace brdfmap
