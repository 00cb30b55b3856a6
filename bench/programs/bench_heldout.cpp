// bench_heldout: held-out prediction on goniometer-like sampling (issue 10). Each suite
// material is sampled like a Light Tec Mini-Diff V2 (theta_i 0, 20, 40, 60 deg at phi_i 180 deg;
// theta_o 0..75 deg step 1, phi_o step 10 deg; theta_o = 0 once), then a block of directions is
// hidden from the fit and predicted:
//   (a) incidence: fit on theta_i <= 40 deg, predict theta_i = 60 deg (every outgoing direction);
//   (b) elevation: fit on theta_o <= 60 deg, predict 60 < theta_o <= 75 deg;
//   (c) azimuth gap: fit without phi_o in [50, 130] deg, predict those azimuths.
// Every method is scored on the hidden pairs against the noise-free truth (relative RMS of
// cosine-weighted values and log RMS, the formulas of core/fit/accuracy.h, and the log ratio
// RMS ln((f^ + 1e-3) / (f + 1e-3)) the real-data bench uses). States the goals as met or missed.
//
// Besides the four suite materials (whose goals are issue 10's), truths outside the model's
// family (synth/coated_paint.h), chosen once like the suite's: a clear coat (eta 1.5, GGX alpha
// 0.08) over a Lambertian base (Fresnel transmission at both ends), the same with a second
// roughness scale (30 % of the lobe at alpha 0.3), a sharp coat (alpha 0.04) seen through a 2 deg
// detector aperture, and the coat with the goniometer artifact of real scans (one wavelength
// column stays at 8 1/sr at theta_i = 60, theta_o 65-75 deg, forward) in its training values only:
// a fit that follows the artifact is scored against the truth without it.
//
// Usage: bench_heldout --fragments DIR --plots DIR [--quick]
//   --quick: two materials, clean only (a smoke run).
// Writes DIR/heldout.md and DIR/heldout.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "baselines/ggx_baseline.h"
#include "baselines/interpolation_baseline.h"
#include "baselines/nearest_neighbour_baseline.h"
#include "baselines/tabulated_ndf_baseline.h"
#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "export/ggx_approximation.h"
#include "fit/accuracy.h"
#include "fit/fitter.h"
#include "suite/material_suite.h"
#include "suite/suite_runner.h"
#include "synth/coated_paint.h"
#include "synth/sample_table.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

// The layout (degrees): a Mini-Diff V2 with theta_o capped at 75 deg, where real instruments
// start to taper their values.
const std::vector<double> kIncidenceDeg{0.0, 20.0, 40.0, 60.0};
const std::vector<double> kPhiIDeg{180.0};
constexpr double kThetaOStepDeg = 1.0;
constexpr double kPhiOStepDeg = 10.0;
constexpr double kThetaOMaxDeg = 75.0;
/// Angle comparisons on layout values (radians); the layout's angles are exact multiples.
constexpr double kEps = 1e-9;

/// One held-out protocol.
struct Protocol {
  std::string key;          ///< "a", "b", "c"
  std::string name;         ///< "incidence", ...
  std::string description;  ///< one line for the report
  std::function<bool(const BrdfSample&)> held_out;
  bool azimuth_gap = false;  ///< the linear-in-phi baseline applies
};

std::vector<Protocol> protocols() {
  const double gap_begin = degrees_to_radians(50.0) - kEps;
  const double gap_end = degrees_to_radians(130.0) + kEps;
  return {
      {"a", "incidence", "fit on theta_i <= 40 deg, predict theta_i = 60 deg",
       [](const BrdfSample& s) { return s.theta_i > degrees_to_radians(40.0) + kEps; }, false},
      {"b", "elevation", "fit on theta_o <= 60 deg, predict 60 < theta_o <= 75 deg",
       [](const BrdfSample& s) { return s.theta_o > degrees_to_radians(60.0) + kEps; }, false},
      {"c", "azimuth gap", "fit without phi_o in [50, 130] deg, predict it",
       [gap_begin, gap_end](const BrdfSample& s) {
         return s.theta_o > kEps && s.phi_o >= gap_begin && s.phi_o <= gap_end;
       },
       true},
  };
}

/// One material in one variant (clean or noisy), sampled on the layout.
struct Case {
  const SuiteMaterial* material = nullptr;
  bool noisy = false;
  bool outside_family = false;  ///< a truth outside the model's family (not in issue 10's goals)
  std::string name;  ///< "<material>" or "<material>+noise"
  BrdfTable table;
};

/// Predictions of a method for the held-out pairs (std::nullopt: the method has no value).
using Predictions = std::vector<std::optional<Rgb>>;

/// Held-out errors (core/fit/accuracy.h formulas on an explicit pair list).
struct HeldoutScore {
  double rel = std::numeric_limits<double>::quiet_NaN();
  double log = std::numeric_limits<double>::quiet_NaN();
  double log_ratio = std::numeric_limits<double>::quiet_NaN();  ///< RMS ln((f^ + 1e-3) / (f + 1e-3))
  std::size_t holes = 0;  ///< pairs without a prediction (left out of the sums)
};

HeldoutScore score(const std::vector<DirectionPair>& pairs, const std::vector<Rgb>& truth,
                   const Predictions& predicted) {
  double squared_error = 0.0, squared_truth = 0.0, squared_log = 0.0, squared_ratio = 0.0;
  std::size_t values = 0;
  HeldoutScore out;
  out.holes = 0;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (!predicted[p]) {
      ++out.holes;
      continue;
    }
    const double cosine = std::cos(pairs[p].theta_i);
    for (int c = 0; c < 3; ++c) {
      const double f = truth[p][c] * cosine;
      const double f_hat = (*predicted[p])[c] * cosine;
      squared_error += (f_hat - f) * (f_hat - f);
      squared_truth += f * f;
      const double dl = std::log1p(std::max(f_hat, 0.0)) - std::log1p(std::max(f, 0.0));
      squared_log += dl * dl;
      const double lr = std::log((std::max((*predicted[p])[c], 0.0) + 1e-3) / (std::max(truth[p][c], 0.0) + 1e-3));
      squared_ratio += lr * lr;
      ++values;
    }
  }
  if (values > 0) {
    out.rel = squared_truth > 0.0 ? std::sqrt(squared_error / squared_truth) : 0.0;
    out.log = std::sqrt(squared_log / static_cast<double>(values));
    out.log_ratio = std::sqrt(squared_ratio / static_cast<double>(values));
  }
  return out;
}

Predictions evaluate_on(const BrdfFunction& model, const std::vector<DirectionPair>& pairs) {
  Predictions out;
  out.reserve(pairs.size());
  for (const DirectionPair& p : pairs) {
    out.push_back(model.evaluate(direction_from_spherical(p.theta_i, p.phi_i),
                                 direction_from_spherical(p.theta_o, p.phi_o)));
  }
  return out;
}

/// Sorted distinct values (within kEps).
std::vector<double> distinct(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  std::vector<double> out;
  for (double v : values) {
    if (out.empty() || v - out.back() > kEps) out.push_back(v);
  }
  return out;
}

std::size_t index_of(const std::vector<double>& axis, double value) {
  const auto it = std::lower_bound(axis.begin(), axis.end(), value - kEps);
  return static_cast<std::size_t>(it - axis.begin());
}

/// The observed samples of a layout table as a gridded table for TableInterpolator: the axes
/// are the distinct observed theta_i, phi_i, theta_o and (theta_o > 0) phi_o values; the
/// single theta_o = 0 sample of an incidence fills every phi_o node of that row (it is one
/// direction); nodes without a sample are missing. Nothing is estimated here.
BrdfTable regrid_observed(const BrdfTable& table) {
  std::vector<double> ti, pi, to, po;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    ti.push_back(s.theta_i);
    pi.push_back(s.phi_i);
    to.push_back(s.theta_o);
    if (s.theta_o > kEps) po.push_back(s.phi_o);
  }
  RegularGrid grid;
  grid.theta_i = distinct(ti);
  grid.phi_i = distinct(pi);
  grid.theta_o = distinct(to);
  grid.phi_o = distinct(po);
  if (grid.phi_o.empty()) grid.phi_o = {0.0};
  BrdfTable out;
  out.channel_count = table.channel_count;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.samples.resize(grid.size());
  for (std::size_t a = 0; a < grid.theta_i.size(); ++a)
    for (std::size_t b = 0; b < grid.phi_i.size(); ++b)
      for (std::size_t c = 0; c < grid.theta_o.size(); ++c)
        for (std::size_t d = 0; d < grid.phi_o.size(); ++d) {
          BrdfSample& s = out.samples[grid.index(a, b, c, d)];
          s.theta_i = grid.theta_i[a];
          s.phi_i = grid.phi_i[b];
          s.theta_o = grid.theta_o[c];
          s.phi_o = grid.phi_o[d];
          s.missing = true;
          s.value = {nan, nan, nan};
        }
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    const std::size_t a = index_of(grid.theta_i, s.theta_i), b = index_of(grid.phi_i, s.phi_i),
                      c = index_of(grid.theta_o, s.theta_o);
    if (s.theta_o > kEps) {
      BrdfSample& node = out.samples[grid.index(a, b, c, index_of(grid.phi_o, s.phi_o))];
      node.missing = false;
      node.value = s.value;
    } else {
      for (std::size_t d = 0; d < grid.phi_o.size(); ++d) {
        BrdfSample& node = out.samples[grid.index(a, b, c, d)];
        node.missing = false;
        node.value = s.value;
      }
    }
  }
  out.grid = std::move(grid);
  return out;
}

/// Linear interpolation in phi_o along each (theta_i, phi_i, theta_o) ring of observed samples:
/// between the nearest observed azimuths below and above (periodic). No value when the ring
/// has no observed sample.
Predictions linear_in_phi(const BrdfTable& table, const std::vector<DirectionPair>& pairs) {
  using Key = std::tuple<long long, long long, long long>;
  auto key = [](double a, double b, double c) {
    return Key{std::llround(a * 1e6), std::llround(b * 1e6), std::llround(c * 1e6)};
  };
  std::map<Key, std::vector<std::pair<double, Rgb>>> rings;
  for (const BrdfSample& s : table.samples) {
    if (!s.missing) rings[key(s.theta_i, s.phi_i, s.theta_o)].push_back({s.phi_o, s.value});
  }
  for (auto& [k, ring] : rings) {
    std::sort(ring.begin(), ring.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
  }
  Predictions out;
  for (const DirectionPair& p : pairs) {
    const auto it = rings.find(key(p.theta_i, p.phi_i, p.theta_o));
    if (it == rings.end()) {
      out.push_back(std::nullopt);
      continue;
    }
    const auto& ring = it->second;
    const double phi = wrap_angle(p.phi_o);
    // First observed azimuth above phi (wrapping to the first one), and the one before it.
    std::size_t upper = static_cast<std::size_t>(
        std::upper_bound(ring.begin(), ring.end(), phi,
                         [](double v, const auto& e) { return v < e.first; }) -
        ring.begin());
    const std::size_t lower = upper == 0 ? ring.size() - 1 : upper - 1;
    if (upper == ring.size()) upper = 0;
    double span = ring[upper].first - ring[lower].first;
    double offset = phi - ring[lower].first;
    if (span <= 0.0) span += kTwoPi;
    if (offset < 0.0) offset += kTwoPi;
    const double w = ring.size() == 1 ? 0.0 : offset / span;
    Rgb v;
    for (int c = 0; c < 3; ++c) v[c] = (1.0 - w) * ring[lower].second[c] + w * ring[upper].second[c];
    out.push_back(v);
  }
  return out;
}

/// What a method returns: its predictions for the held-out pairs and, when it is a
/// BrdfFunction, the function itself (used to cross-check the scoring).
struct MethodOutput {
  std::shared_ptr<const BrdfFunction> model;
  Predictions predictions;
  std::string note;
};

using PredictFunction =
    std::function<MethodOutput(const BrdfTable&, const std::vector<DirectionPair>&)>;

/// A method: fits the training table and predicts the held-out pairs.
struct Method {
  std::string name;
  std::string key;  ///< brdfmap, b1, b2, b3, nn, phi
  bool azimuth_only = false;
  PredictFunction predict;
};

PredictFunction from_fit(const FitFunction& fit) {
  return [fit](const BrdfTable& table, const std::vector<DirectionPair>& pairs) {
    FittedModel m = fit(table);
    MethodOutput out;
    out.note = m.note;
    out.model = m.brdf;
    out.predictions = m.brdf ? evaluate_on(*m.brdf, pairs) : Predictions(pairs.size());
    return out;
  };
}

/// One method on one case and protocol.
struct Cell {
  HeldoutScore score;
  double seconds = 0.0;
  bool failed = false;
  bool applicable = true;
  std::string note;
};

/// An error for the tables: 4 decimals, or 2 significant digits below 0.001 (B3 on a GGX truth
/// is exact to rounding and must not print as 0).
std::string number(double v) {
  if (!std::isfinite(v)) return "—";
  if (v != 0.0 && std::abs(v) < 1e-3) return format("%.1e", v);
  return format("%.4f", v);
}

std::string cell_text(const Cell& c) {
  if (!c.applicable) return "n/a";
  if (c.failed) return "fail";
  std::string text = number(c.score.rel) + " / " + number(c.score.log);
  if (c.score.holes > 0) text += format(" (%zu holes)", c.score.holes);
  return text;
}

/// The goniometer artifact of real scans (the real-data bench's Mini-Diff files): the first
/// wavelength column stays at 8 1/sr at theta_i = 60 deg, theta_o 65-75 deg, phi_o within 40 deg
/// of the forward direction, while the others fall.
void add_grazing_artifact(BrdfTable& table) {
  for (BrdfSample& s : table.samples) {
    if (s.missing) continue;
    const double ti = radians_to_degrees(s.theta_i), to = radians_to_degrees(s.theta_o);
    const double po = radians_to_degrees(s.phi_o);
    const bool forward = po <= 40.0 + 1e-6 || po >= 320.0 - 1e-6;
    if (std::abs(ti - 60.0) < 1e-6 && to >= 65.0 - 1e-6 && forward) s.value[0] = 8.0;
  }
}

/// The truths outside the model's family: per protocol and case brdfmap default against the
/// baselines in the log ratio and rel, and how often it is the best.
std::string outside_family_section(const std::vector<Protocol>& protos, const std::vector<Case>& cases,
                                   const std::vector<Method>& methods,
                                   const std::vector<std::vector<std::vector<Cell>>>& results, std::size_t own) {
  std::vector<std::size_t> rows;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    if (cases[c].outside_family) rows.push_back(c);
  }
  if (rows.empty()) return "";
  std::string out =
      "\n### Truths outside the model's family\n\n"
      "Coated-paint truths (`synth/coated_paint.h`): the exact Fresnel reflectance of a clear coat "
      "and its transmission at both ends over a Lambertian base, a second roughness scale, a "
      "detector aperture, and a goniometer artifact column in the training values (scored against "
      "the truth without it). None is in the model's family, so no method reproduces them to "
      "rounding and the suite does not saturate here. Cells are `log ratio / rel`: the RMS of "
      "ln((f^ + 1e-3) / (f + 1e-3)) over the hidden pairs and channels (the real-data bench's "
      "metric: every direction counts alike) and the relative RMS of cosine-weighted values.\n\n";
  for (std::size_t p = 0; p < protos.size(); ++p) {
    std::vector<std::string> header{"case"};
    for (const Method& m : methods) {
      if (!m.azimuth_only || protos[p].azimuth_gap) header.push_back(m.name);
    }
    MarkdownTable table(header);
    for (std::size_t c : rows) {
      std::vector<std::string> row{cases[c].name};
      for (std::size_t m = 0; m < methods.size(); ++m) {
        const Cell& cell = results[p][c][m];
        if (!cell.applicable) continue;
        row.push_back(cell.failed ? "fail" : number(cell.score.log_ratio) + " / " + number(cell.score.rel));
      }
      table.add_row(row);
    }
    out += format("#### (%s) %s\n\n", protos[p].key.c_str(), protos[p].name.c_str()) + table.str() + "\n";
  }
  // How often brdfmap default has the lowest log ratio of every applicable method.
  int best = 0, total = 0;
  std::string others;
  for (std::size_t p = 0; p < protos.size(); ++p) {
    for (std::size_t c : rows) {
      const Cell& mine = results[p][c][own];
      ++total;
      bool lowest = !mine.failed;
      std::string winner;
      for (std::size_t m = 0; m < methods.size() && lowest; ++m) {
        const Cell& cell = results[p][c][m];
        if (m == own || !cell.applicable || cell.failed) continue;
        if (cell.score.log_ratio < mine.score.log_ratio) {
          lowest = false;
          winner = methods[m].name;
        }
      }
      if (lowest) {
        ++best;
      } else {
        others += format(" (%s) %s: %s;", protos[p].key.c_str(), cases[c].name.c_str(), winner.c_str());
      }
    }
  }
  out += format("- Outside the family: brdfmap default has the lowest held-out log ratio of all methods in %d of "
                "%d protocol x case cells.%s\n",
                best, total, others.empty() ? "" : (" Beaten on:" + others).c_str());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  const double start = now_seconds();
  const std::vector<SuiteMaterial> materials = suite_materials();
  const SynthGrid layout =
      SynthGrid::instrument(kIncidenceDeg, kPhiIDeg, kThetaOStepDeg, kPhiOStepDeg, kThetaOMaxDeg);

  std::vector<Case> cases;
  std::uint64_t seed = 2001;
  // One case: the material sampled on the layout, with the suite's noise when `noisy` (seeds in
  // the order the cases are made).
  auto add_case = [&](const SuiteMaterial& material, bool noisy, bool outside_family) {
    NoiseOptions noise;
    if (noisy) {
      noise.relative_sigma = kNoiseRelativeSigma;
      noise.additive_sigma = kNoiseAdditiveSigma;
    }
    Case c;
    c.material = &material;
    c.noisy = noisy;
    c.outside_family = outside_family;
    c.name = noisy ? material.name + "+noise" : material.name;
    c.table = sample_table(*material.truth, layout, {}, noise, seed++);
    cases.push_back(std::move(c));
  };
  for (const SuiteMaterial& material : materials) {
    if (cli.quick && cases.size() >= 2) break;
    for (bool noisy : {false, true}) {
      if (!(noisy && cli.quick)) add_case(material, noisy, false);
    }
  }
  const std::vector<SuiteMaterial> outside = outside_family_materials();
  for (const SuiteMaterial& material : outside) {
    if (cli.quick) break;
    if (material.name == "coat+artifact") {
      // A noisy scan, named by its material alone, with the artifact in its values.
      add_case(material, true, true);
      cases.back().name = material.name;
      add_grazing_artifact(cases.back().table);
      continue;
    }
    for (bool noisy : {false, true}) add_case(material, noisy, true);
  }

  const FitOptions defaults;
  std::vector<Method> methods;
  methods.push_back({format("brdfmap default (%s %s %s)", to_string(defaults.quality),
                            to_string(defaults.missing_mode), to_string(defaults.density_form)),
                     "brdfmap", false, from_fit(brdfmap_fit_function(defaults))});
  {
    // The mixture profile alone: what the closed form of the default changes off the data.
    FitOptions mixture = defaults;
    mixture.profile = ProfileMode::mixture;
    methods.push_back({"brdfmap profile mixture", "brdfmap_mixture", false,
                       from_fit(brdfmap_fit_function(mixture))});
  }
  methods.push_back({"B1 interpolation, theta clamped", "b1", false,
                     from_fit([](const BrdfTable& table) {
                       FittedModel m;
                       m.brdf = make_interpolation_baseline(regrid_observed(table), &m.note);
                       return m;
                     })});
  methods.push_back({"B2 tabulated NDF, no prior", "b2", false,
                     from_fit([](const BrdfTable& table) {
                       FittedModel m;
                       m.brdf = std::make_shared<TabulatedNdfBrdf>(fit_tabulated_ndf(table));
                       return m;
                     })});
  methods.push_back({"B3 GGX+Lambert LM, log residual", "b3", false,
                     from_fit([](const BrdfTable& table) {
                       FittedModel m;
                       m.brdf = std::make_shared<GgxBaselineBrdf>(fit_ggx_baseline(table).parameters);
                       return m;
                     })});
  methods.push_back({"nearest neighbour", "nn", false, from_fit([](const BrdfTable& table) {
                       FittedModel m;
                       m.brdf = std::make_shared<NearestNeighbourBrdf>(table);
                       return m;
                     })});
  methods.push_back({"linear in phi_o across the gap", "phi", true,
                     [](const BrdfTable& table, const std::vector<DirectionPair>& pairs) {
                       MethodOutput out;
                       out.predictions = linear_in_phi(table, pairs);
                       return out;
                     }});

  const std::vector<Protocol> protos = protocols();
  // results[protocol][case][method]
  std::vector<std::vector<std::vector<Cell>>> results(
      protos.size(), std::vector<std::vector<Cell>>(cases.size(), std::vector<Cell>(methods.size())));
  std::vector<std::vector<std::size_t>> held_counts(protos.size(),
                                                    std::vector<std::size_t>(cases.size()));
  // The rounding floor of a GGX truth: its own parameters through the model's formula
  // (model_of_ggx), no fit. No fit within the model family can be closer to the truth than the
  // arithmetic of the two formulas (D G1 G1 F / (4 cos cos) and p <h.n> F / (4 g g)) allows.
  std::vector<std::vector<std::optional<HeldoutScore>>> floors(
      protos.size(), std::vector<std::optional<HeldoutScore>>(cases.size()));
  std::vector<std::string> consistency;
  std::string csv = "protocol,case,method,held_out_pairs,training_samples,rel_rms,log_rms,holes,"
                    "fit_seconds,failed,note,log_ratio_rms\n";
  for (std::size_t p = 0; p < protos.size(); ++p) {
    for (std::size_t c = 0; c < cases.size(); ++c) {
      BrdfTable training = cases[c].table;
      std::vector<DirectionPair> held;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      for (BrdfSample& s : training.samples) {
        if (!protos[p].held_out(s)) continue;
        held.push_back({s.theta_i, s.phi_i, s.theta_o, s.phi_o});
        s.missing = true;
        s.value = {nan, nan, nan};
      }
      held_counts[p][c] = held.size();
      std::vector<Rgb> truth;
      truth.reserve(held.size());
      for (const DirectionPair& d : held) {
        truth.push_back(*cases[c].material->truth->evaluate(
            direction_from_spherical(d.theta_i, d.phi_i), direction_from_spherical(d.theta_o, d.phi_o)));
      }
      if (const auto* ggx = dynamic_cast<const AnisotropicGgx*>(cases[c].material->truth.get())) {
        const FittedBrdf own_formula(model_of_ggx(ggx->parameters()));
        floors[p][c] = score(held, truth, evaluate_on(own_formula, held));
      }
      for (std::size_t m = 0; m < methods.size(); ++m) {
        Cell& cell = results[p][c][m];
        if (methods[m].azimuth_only && !protos[p].azimuth_gap) {
          cell.applicable = false;
          continue;
        }
        const double t0 = now_seconds();
        MethodOutput output;
        try {
          output = methods[m].predict(training, held);
        } catch (const std::exception& e) {
          output = MethodOutput{};
          output.note = e.what();
        }
        if (output.predictions.size() != held.size()) output.predictions.assign(held.size(), std::nullopt);
        cell.seconds = now_seconds() - t0;
        cell.note = output.note;
        cell.score = score(held, truth, output.predictions);
        cell.failed = cell.score.holes == held.size();
        // The explicit-list score must agree with core/fit/accuracy.h (cut beyond every theta,
        // so every pair is in its "observed" region).
        if (output.model && !cell.failed) {
          const AccuracyReport check =
              measure_accuracy(*output.model, *cases[c].material->truth, held, kHalfPi + 1.0);
          const auto differs = [](double x, double y) { return std::abs(x - y) > 1e-9 * (1.0 + y); };
          if (differs(check.observed.rel_rms_cos, cell.score.rel) ||
              differs(check.observed.log_rms, cell.score.log) ||
              check.observed.undefined != cell.score.holes) {
            consistency.push_back(format("(%s) %s, %s: rel %.6g log %.6g vs %.6g / %.6g",
                                         protos[p].key.c_str(), cases[c].name.c_str(),
                                         methods[m].name.c_str(), cell.score.rel, cell.score.log,
                                         check.observed.rel_rms_cos, check.observed.log_rms));
          }
        }
        std::fprintf(stderr, "(%s) %-14s %-34s rel %.4f log %.4f holes %zu  %.2fs %s\n",
                     protos[p].key.c_str(), cases[c].name.c_str(), methods[m].name.c_str(),
                     cell.score.rel, cell.score.log, cell.score.holes, cell.seconds,
                     cell.note.c_str());
        csv += format("%s,%s,%s,%zu,%zu,%.6g,%.6g,%zu,%.4g,%d,%s,%.6g\n", csv_field(protos[p].name).c_str(),
                      csv_field(cases[c].name).c_str(), csv_field(methods[m].name).c_str(), held.size(),
                      training.observed_count(), cell.score.rel, cell.score.log, cell.score.holes,
                      cell.seconds, cell.failed ? 1 : 0, csv_field(cell.note).c_str(), cell.score.log_ratio);
      }
    }
  }
  write_text_file(cli.fragments + "/heldout.csv", csv);

  std::string out = "## Held-out prediction on goniometer-like sampling\n\n";
  out += format(
      "Layout: a Light Tec Mini-Diff V2 (`SynthGrid::instrument`): theta_i 0, 20, 40, 60 deg at "
      "phi_i 180 deg; theta_o 0..75 deg step 1 (above 75 deg instruments taper their values, so "
      "it is left out), phi_o 0..350 deg step 10, theta_o = 0 once per incidence: %zu direction "
      "pairs x 3 channels per material. Each protocol hides a block of these pairs from the fit "
      "(marked missing in the table the method receives) and scores the prediction there against "
      "the noise-free truth: relative RMS of cosine-weighted values / RMS of log(1 + f cos "
      "theta_i) differences (the core/fit/accuracy.h formulas on the hidden pair list). Cells are "
      "`rel / log`; `n/a` = the method does not apply to the protocol. Noisy cases (`+noise`: "
      "%.0f %% multiplicative + additive sigma %.3g 1/sr) fit noisy values and are still scored "
      "against the clean truth. Goals are evaluated on the clean cases. B1 needs a gridded table: "
      "the training samples are put on the grid of their own distinct angles (the theta_o = 0 "
      "sample copied to every phi_o node) and interpolated with theta clamped to the training "
      "range; in (c) its phi_o axis skips the gap, so it is linear in phi_o across it like the "
      "linear-in-phi baseline. The nearest neighbour uses chord distances of both directions, "
      "reciprocity included. B3's model family contains the two GGX truths (plastic, brushed): on "
      "clean data it recovers them to rounding, so within 1.25x of B3 there asks for an "
      "essentially exact fit. One fit per cell, single-threaded; per-cell numbers and fit times in "
      "`heldout.csv` next to this report.\n\n",
      layout.pairs.size(), 100.0 * kNoiseRelativeSigma, kNoiseAdditiveSigma);
  for (const std::string& line : consistency) {
    out += "- Scoring check: the explicit-list score differs from measure_accuracy: " + line + "\n";
  }
  if (!consistency.empty()) out += "\n";

  for (std::size_t p = 0; p < protos.size(); ++p) {
    std::vector<std::string> header{"material"};
    for (const Method& m : methods) {
      if (!m.azimuth_only || protos[p].azimuth_gap) header.push_back(m.name);
    }
    MarkdownTable table(header);
    for (std::size_t c = 0; c < cases.size(); ++c) {
      if (cases[c].outside_family) continue;
      std::vector<std::string> row{cases[c].name};
      for (std::size_t m = 0; m < methods.size(); ++m) {
        if (results[p][c][m].applicable) row.push_back(cell_text(results[p][c][m]));
      }
      table.add_row(row);
    }
    out += format("### (%s) %s: %s (%zu held-out pairs, %zu training samples)\n\n",
                  protos[p].key.c_str(), protos[p].name.c_str(), protos[p].description.c_str(),
                  held_counts[p][0], layout.pairs.size() - held_counts[p][0]);
    out += table.str() + "\n";
  }

  // Goals, on the clean cases.
  auto method_index = [&](const std::string& key) {
    for (std::size_t m = 0; m < methods.size(); ++m)
      if (methods[m].key == key) return m;
    return methods.size();
  };
  const std::size_t own = method_index("brdfmap");
  out += "### Held-out goals\n\n";
  struct Goal {
    std::string key;
    std::string label;
  };
  const std::vector<Goal> below_goals{{"nn", "nearest neighbour"},
                                      {"b1", "B1 clamped interpolation"},
                                      {"phi", "linear in phi_o across the gap (protocol c)"},
                                      {"b2", "B2 tabulated NDF"}};
  for (const char* metric : {"rel", "log"}) {
    const bool rel = std::string(metric) == "rel";
    const char* metric_label = rel ? "relative RMS" : "log RMS";
    auto value = [&](const Cell& cell) {
      return cell.failed ? std::numeric_limits<double>::infinity()
                         : (rel ? cell.score.rel : cell.score.log);
    };
    for (const Goal& goal : below_goals) {
      const std::size_t other = method_index(goal.key);
      int met = 0, total = 0;
      std::string misses;
      for (std::size_t p = 0; p < protos.size(); ++p) {
        for (std::size_t c = 0; c < cases.size(); ++c) {
          if (cases[c].noisy || cases[c].outside_family || !results[p][c][other].applicable) continue;
          ++total;
          const double a = value(results[p][c][own]), b = value(results[p][c][other]);
          if (a < b) {
            ++met;
          } else {
            misses += format(" (%s) %s %s vs %s;", protos[p].key.c_str(), cases[c].name.c_str(),
                             number(a).c_str(), number(b).c_str());
          }
        }
      }
      out += format("- Goal (issue 10): held-out %s of brdfmap default below %s on every "
                    "material and protocol, %d of %d: %s%s\n",
                    metric_label, goal.label.c_str(), met, total, goal_word(met == total),
                    misses.empty() ? "" : (" Missed on:" + misses).c_str());
    }
    {
      const std::size_t b3 = method_index("b3");
      int met = 0, total = 0;
      std::string misses;
      for (std::size_t p = 0; p < protos.size(); ++p) {
        for (std::size_t c = 0; c < cases.size(); ++c) {
          if (cases[c].noisy || cases[c].outside_family) continue;
          const bool ggx_truth =
              cases[c].material->name == "plastic" || cases[c].material->name == "brushed";
          ++total;
          const double a = value(results[p][c][own]), b = value(results[p][c][b3]);
          const bool ok = ggx_truth ? a <= 1.25 * b : a < b;
          if (ok) {
            ++met;
          } else {
            misses += format(" (%s) %s %s vs %s (x%.3g);", protos[p].key.c_str(),
                             cases[c].name.c_str(), number(a).c_str(), number(b).c_str(), a / b);
          }
        }
      }
      out += format("- Goal (issue 10): held-out %s of brdfmap default within 1.25x of B3 GGX LM "
                    "where the truth is GGX (plastic, brushed) and below it elsewhere, %d of %d: "
                    "%s%s\n",
                    metric_label, met, total, goal_word(met == total),
                    misses.empty() ? "" : (" Missed on:" + misses).c_str());
      // The same with the GGX cells held against the larger of B3 and the rounding floor.
      int floor_met = 0;
      std::string floor_cells;
      for (std::size_t p = 0; p < protos.size(); ++p) {
        for (std::size_t c = 0; c < cases.size(); ++c) {
          if (cases[c].noisy || cases[c].outside_family) continue;
          const double a = value(results[p][c][own]), b = value(results[p][c][b3]);
          if (!floors[p][c]) {
            floor_met += a < b ? 1 : 0;
            continue;
          }
          const double f = rel ? floors[p][c]->rel : floors[p][c]->log;
          floor_met += a <= 1.25 * std::max(b, f) ? 1 : 0;
          floor_cells += format(" (%s) %s %s, floor %s, B3 %s;", protos[p].key.c_str(), cases[c].name.c_str(),
                                number(a).c_str(), number(f).c_str(), number(b).c_str());
        }
      }
      out += format("- Held-out %s of brdfmap default within 1.25x of the larger of B3 and the rounding "
                    "floor where the truth is GGX (the floor: the truth's own parameters evaluated "
                    "through brdfmap's model, no fit), below B3 elsewhere, %d of %d: %s. GGX cells:%s\n",
                    metric_label, floor_met, total, goal_word(floor_met == total), floor_cells.c_str());
    }
  }
  out += outside_family_section(protos, cases, methods, results, own);
  out += format("\nRun time of this section: %.0f s.\n\n", now_seconds() - start);
  write_text_file(cli.fragments + "/heldout.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
