// brdfmap fit: fit the semi-parametric Ashikhmin-Shirley model to a table, write DIR/fit.json
// (or FILE.json).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/table_read_options.h"
#include "fit/fitter.h"
#include "json/fit_json.h"
#include "fit/fit_option_table.h"
#include "json/table_io.h"
#include "math/errors.h"

namespace brdfmap::cli {
namespace {

/// The flags of `brdfmap fit`: the input's, then every fit option of fit_option_table() (the
/// same table the HTTP query and fit.json read), then the summary's.
std::vector<OptionSpec> fit_option_specs() {
  std::vector<OptionSpec> specs = {
      {"format", "NAME", "input format: csv, json, utia, merl, astm, rgl (default: detected)"},
      {"encoding", "NAME", "UTIA value encoding: linear (default), srgb, utia_scaled"},
      {"out", "DIR", "output directory for fit.json, or the file itself when it ends in .json; "
                     "also -o (default: .)"},
  };
  for (const FitOptionRow& row : fit_option_table()) specs.push_back({row.flag, row.metavar, fit_option_help(row)});
  specs.push_back({"quiet", "", "no progress line on stderr"});
  return with_table_read_options(specs);
}

/// Where fit.json goes: OUT/fit.json, or OUT itself when it names a .json file (its folder is
/// created either way).
std::filesystem::path fit_json_path(const std::string& out) {
  const std::filesystem::path path(out);
  if (path.extension() == ".json") {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    return path;
  }
  std::filesystem::create_directories(path);
  return path / "fit.json";
}

/// Checks the options that take a name (text rows) on their own, so that an unknown name is a
/// usage error (exit 2) like an unknown option, `--model phong` or `export --to blender`; a
/// number outside its range stays bad input (exit 3).
void check_named_options(const std::map<std::string, std::string>& values) {
  for (const FitOptionRow& row : fit_option_table()) {
    const auto it = values.find(row.key);
    if (row.kind != FitOptionKind::text || it == values.end()) continue;
    FitOptions scratch;
    try {
      row.set(scratch, it->second);
    } catch (const InvalidArgument& e) {
      throw UsageError(std::string("--") + row.flag + ": " + e.what());
    }
  }
}

/// Percent of a share in [0, 1], for the summary.
double percent(double share) { return 100.0 * share; }

/// The fit's agreement with the samples it was fitted to (FitDiagnostics::quality), and what an
/// iteration-capped result means.
void print_quality(const FitDiagnostics& d, double tolerance, bool refined_as_ggx) {
  const FitQuality& q = d.quality;
  if (!q.assessed) {
    if (d.status != FitStatus::failed) std::printf("quality     not assessed\n");
  } else {
    std::printf("quality     on %zu observed samples: rel RMS (cos-weighted) r/g/b "
                "%.4f/%.4f/%.4f (all %.4f), log RMS %.4f/%.4f/%.4f (all %.4f)\n",
                q.samples, q.channels[0].rel_rms_cos, q.channels[1].rel_rms_cos,
                q.channels[2].rel_rms_cos, q.rel_rms_cos, q.channels[0].log_rms,
                q.channels[1].log_rms, q.channels[2].log_rms, q.log_rms);
    const LogRatioRegion& l = q.worst_log_region;
    std::printf("            log-ratio RMS ln((f^ + 1e-3) / (f + 1e-3)) r/g/b %.4f/%.4f/%.4f (all %.4f)",
                q.channels[0].log_ratio_rms, q.channels[1].log_ratio_rms, q.channels[2].log_ratio_rms,
                q.log_ratio_rms);
    if (l.samples > 0) {
      std::printf(", worst at theta_i %g-%g, theta_o %g-%g deg (%.0f%% of it)", l.theta_i_min_deg,
                  l.theta_i_max_deg, l.theta_o_min_deg, l.theta_o_max_deg, percent(l.share));
    }
    std::printf("\n");
    const ResidualRegion& w = q.worst_region;
    if (w.samples > 0) {
      std::printf("            worst region theta_i %g-%g, theta_o %g-%g deg (%.0f%% of the "
                  "residual; rel RMS %.4f over its %zu samples)\n",
                  w.theta_i_min_deg, w.theta_i_max_deg, w.theta_o_min_deg, w.theta_o_max_deg,
                  percent(w.share), w.rel_rms_cos, w.samples);
    } else {
      std::printf("            no residual: the model reproduces every compared sample\n");
    }
  }
  if (d.status == FitStatus::iteration_cap && refined_as_ggx) {
    // The GGX refinement's lobe was kept: its iteration limit, not the outer cap, ended the fit.
    std::printf("cap         the GGX refinement's iteration limit stopped the fit; the result is usable, "
                "but its last step still moved the predictions by %.3g (tolerance %.3g)\n",
                q.last_relative_change, tolerance);
  } else if (d.status == FitStatus::iteration_cap) {
    if (q.still_moving) {
      std::printf("cap         the outer iteration cap stopped the fit; the result is usable, but "
                  "it was still moving (last relative change %.3g > tolerance %.3g): more outer "
                  "iterations (--max-outer) could change it\n",
                  q.last_relative_change, tolerance);
    } else {
      std::printf("cap         the outer iteration cap stopped the fit; the result is usable and "
                  "was no longer moving (last relative change %.3g, tolerance %.3g)\n",
                  q.last_relative_change, tolerance);
    }
  }
}

void print_summary(const FitResult& r, const std::string& path, double seconds) {
  const FitDiagnostics& d = r.diagnostics;
  const FitParameters& p = r.parameters;
  std::printf("status      %s%s%s\n", to_string(d.status), d.reason.empty() ? "" : ": ",
              d.reason.c_str());
  std::printf("samples     %zu observed, %zu missing\n", d.observed_samples, d.missing_samples);
  std::printf("iterations  %d outer, %d inner EM; %.3f s\n", d.outer_iterations,
              d.inner_iterations, seconds);
  std::printf("options     density %s, missing %s, amplitude %s, rise exponent %s, isotropy %s, profile %s, "
              "tail index %s, noise weighting %s, M %d, N %d, quality %s, R_s range %s\n",
              to_string(r.options.density_form), to_string(r.options.missing_mode),
              to_string(r.options.amplitude), to_string(r.options.rise_exponent), to_string(r.options.isotropy),
              to_string(r.options.profile), to_string(r.options.tail_index), to_string(r.options.noise_weighting),
              r.options.m_components, r.options.n_components, to_string(r.options.quality),
              to_string(r.options.fresnel_range));
  std::printf("rho_d       %.5f %.5f %.5f\n", p.rho_d[0], p.rho_d[1], p.rho_d[2]);
  if (p.body.kind == BodyKind::coated) {
    std::printf("body        coated: rho_d / pi (1 - s (1 - cos theta_i)^5) (1 - s (1 - cos theta_o)^5), s %.4f\n",
                p.body.grazing);
  } else if (p.body.kind == BodyKind::shadowed) {
    std::printf("body        shadowed: rho_d / pi (1 - s (1 - cos theta_i) (1 - cos theta_o)), s %.4f\n", p.body.grazing);
  } else {
    std::printf("body        lambert: rho_d / pi\n");
  }
  if (!p.response.identity()) {
    std::printf("response    spot sigma %.4f %s, sample normal (%.5f, %.5f) in the instrument's frame, "
                "lens distortion kappa %.4f (the material is without them; eval --as-measured applies them)\n",
                p.response.disk_sigma, p.response.chart == SpotChart::disk ? "in the projected disk" : "rad on the sphere",
                p.response.tilt_x, p.response.tilt_y, p.response.distortion);
  }
  std::printf("F(c)        r0 %.5f %.5f %.5f, rise %.5f %.5f %.5f (F = r0 + rise (1 - c)^%g)%s\n",
              p.fresnel_r0[0], p.fresnel_r0[1], p.fresnel_r0[2], p.fresnel_rise[0],
              p.fresnel_rise[1], p.fresnel_rise[2], p.fresnel_exponent,
              d.amplitude_exceeds_bound ? "; F exceeds the physical bound (1.05) for some channel" : "");
  for (std::size_t l = 0; l < p.lobes.size(); ++l) {
    const DensityParameters& lobe = p.lobes[l];
    if (lobe.form == DensityForm::elliptical && lobe.profile == ProfileShape::student_t) {
      std::printf("lobe %zu      %s: alpha_x %.5f alpha_y %.5f phi0 %.2f deg, student-t profile: "
                  "beta %.5f nu %.4f\n",
                  l, to_string(lobe.form), lobe.alpha_x, lobe.alpha_y,
                  radians_to_degrees(lobe.phi0), lobe.profile_beta, lobe.profile_nu);
    } else if (lobe.form == DensityForm::elliptical) {
      std::printf("lobe %zu      %s: alpha_x %.5f alpha_y %.5f phi0 %.2f deg, u: tau %.5f "
                  "gamma %.5f\n",
                  l, to_string(lobe.form), lobe.alpha_x, lobe.alpha_y,
                  radians_to_degrees(lobe.phi0), lobe.u.spacing, lobe.u.offset);
    } else {
      std::printf("lobe %zu      %s: tau %.5f gamma %.5f sigma %.5f lambda %.5f phi0 %.2f deg\n",
                  l, to_string(lobe.form), lobe.u.spacing, lobe.u.offset, lobe.v.spacing,
                  lobe.v.offset, radians_to_degrees(lobe.phi0));
    }
  }
  if (d.status != FitStatus::failed) {
    const std::string word = d.isotropic ? "isotropic" : "anisotropic";
    // The elliptical form's reason starts with its verdict ("anisotropic: ..."); say it once.
    if (d.decisions.isotropy) {
      std::printf("isotropy    %s\n", d.isotropy_reason.c_str());
    } else {
      std::printf("isotropy    %s%s%s\n", word.c_str(), d.isotropy_reason.empty() ? "" : ": ",
                  d.isotropy_reason.c_str());
    }
  }
  if (!d.profile_reason.empty()) std::printf("profile     %s\n", d.profile_reason.c_str());
  if (!d.tail_reason.empty()) std::printf("tail        %s\n", d.tail_reason.c_str());
  if (!d.amplitude_reason.empty()) std::printf("amplitude   %s\n", d.amplitude_reason.c_str());
  if (d.noise.estimated) {
    std::printf("noise       estimated from the residuals: sigma %.3g 1/sr + %.3g %% of the value%s\n",
                d.noise.additive_sigma, 100.0 * d.noise.relative_sigma,
                d.noise.weighted ? "; the lobe was refitted with each sample's weight over its variance"
                                 : "; the noise-weighted refit was not kept (the tail line says why), the unweighted fit is");
  }
  if (!d.log_ratio.reason.empty()) std::printf("log-ratio   %s\n", d.log_ratio.reason.c_str());
  const DownWeightedSamples& dw = d.log_ratio.down_weighted;
  if (dw.values > 0) {
    std::printf("robust      %zu of %zu values down-weighted (|log ratio| above %.3g), r/g/b %zu/%zu/%zu; most "
                "(%zu) at theta_i %g-%g, theta_o %g-%g deg\n",
                dw.values, dw.compared, dw.threshold, dw.per_channel[0], dw.per_channel[1], dw.per_channel[2],
                dw.in_region, dw.theta_i_min_deg, dw.theta_i_max_deg, dw.theta_o_min_deg, dw.theta_o_max_deg);
  }
  const bool refined_as_ggx =
      std::any_of(p.lobes.begin(), p.lobes.end(), [](const DensityParameters& lobe) { return is_ggx_profile(lobe); });
  print_quality(d, r.options.tolerance, refined_as_ggx);
  if (d.status != FitStatus::failed) {
    const QualityVerdict& v = d.verdict;
    // Dark samples alone are no failed check: the fit passes and the line says what the table holds.
    if (v.passes()) {
      std::printf("verdict     passes: rho_d above a quarter of the measured floor, F <= 1, log ratio on the "
                  "fit's rows within the noise floor");
      const HighlightCheck& h = d.verdict.highlight;
      if (h.samples > 0) {
        std::printf(", the highlight within %.0f %% and its channels within %.0f %% of each other",
                    100.0 * std::abs(std::exp(h.median_log_ratio) - 1.0), 100.0 * (std::exp(h.tint()) - 1.0));
      }
      if (!v.line.empty()) std::printf("; %s", v.line.c_str());
      std::printf("\n");
    } else {
      std::printf("verdict     %s\n", d.verdict.line.c_str());
    }
  }
  if (!d.objective_trace.empty()) std::printf("objective   %.6g (final)\n", d.objective_trace.back());
  for (const std::string& note : d.notes) std::printf("note        %s\n", note.c_str());
  std::printf("wrote       %s\n", path.c_str());
}

}  // namespace

int cmd_fit(const Args& args) {
  const std::vector<OptionSpec> specs = fit_option_specs();
  Args expanded;
  for (const std::string& arg : args) expanded.push_back(arg == "-o" ? "--out" : arg);
  const ParsedArgs parsed = parse_args(expanded, specs);
  if (parsed.help) {
    std::cout << format_help("brdfmap fit INPUT [--out DIR|FILE.json] [fit options]",
                             "Fits the semi-parametric Ashikhmin-Shirley model by MAP-EM and "
                             "writes DIR/fit.json (schema brdfmap.fit/1).",
                             specs);
    return kExitOk;
  }
  if (parsed.positional.size() != 1) throw UsageError("expected exactly one INPUT table (see --help)");
  std::map<std::string, std::string> values;
  for (const FitOptionRow& row : fit_option_table()) {
    if (!parsed.has(row.flag)) continue;
    // A switch (no value) given alone means true.
    values[row.key] = row.metavar[0] == '\0' ? std::string("true") : parsed.get(row.flag);
  }
  check_named_options(values);
  const FitOptions options = fit_options_from_strings(values);  // InvalidArgument -> exit 3

  ReadOptions read;
  if (parsed.has("format")) read.format = parse_table_format(parsed.get("format"));
  if (parsed.has("encoding")) read.utia_encoding = parse_utia_encoding(parsed.get("encoding"));
  apply_table_read_options(parsed, read);
  const BrdfTable table = read_table_file(parsed.positional[0], read);

  const std::string out_path = fit_json_path(parsed.get("out", ".")).string();

  const bool quiet = parsed.has("quiet");
  // Into a terminal the progress line is rewritten in place; into a file or a pipe (a log)
  // each stage gets one line of its own instead.
  const bool terminal = isatty(fileno(stderr)) != 0;
  std::string last_stage;
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  bool printed = false;
  const FitResult result = fit_brdf(table, options, [&](const FitProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (quiet) return true;
    if (terminal && now - last < std::chrono::milliseconds(100) && p.stage != "done") return true;
    if (!terminal && p.stage == last_stage) return true;
    last = now;
    last_stage = p.stage;
    // A stage without an objective (binning, the diffuse separation) shows a dash.
    char objective[32] = "          -";
    if (std::isfinite(p.objective)) std::snprintf(objective, sizeof objective, "%11.6g", p.objective);
    std::fprintf(stderr, "%sfit: %-11s outer %d inner %4d objective %s  %3.0f%%%s",
                 terminal ? "\r" : "", p.stage.c_str(), p.outer_iteration, p.inner_iteration,
                 objective, 100.0 * p.fraction, terminal ? "" : "\n");
    printed = terminal;
    return true;
  });
  if (printed) std::fprintf(stderr, "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_fit_file(result, out_path);
  print_summary(result, out_path, seconds);
  return result.diagnostics.status == FitStatus::failed ? kExitFailure : kExitOk;
}

}  // namespace brdfmap::cli
