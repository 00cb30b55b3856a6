#include "real/real_report.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "common/bench_support.h"

namespace brdfmap::bench {
namespace {

constexpr double kIsotropySpreadGoal = 0.01;
constexpr double kRhoDFloorGoal = 0.25;
constexpr double kMiniDiffTrainingGoal = 0.2;
constexpr double kCornellTrainingGoal = 0.3;

std::string number(double v) { return std::isfinite(v) ? format("%.3f", v) : "—"; }
/// A mirror floor: three decimals, or two digits below 0.01 (the RGL files' pairs agree to
/// about 1e-3, which three decimals would print as 0).
std::string floor_number(double v) {
  return std::isfinite(v) && v > 0.0 && v < 0.01 ? format("%.1e", v) : number(v);
}
std::string seconds_text(double v) { return std::isfinite(v) ? format("%.2f", v) : "—"; }

double held_value(const RealRun* run, bool log) {
  if (run == nullptr || run->failed) return std::numeric_limits<double>::infinity();
  return log ? run->held.log : run->held.rel;
}

/// The label of the mirror floor (real_mirror_floor.h) in the tables; "mirror floor" in the CSVs.
constexpr const char* kMirrorFloorLabel = "mirror floor (best symmetric)";

/// The mirror floor of a protocol of a case; nullptr where the table has more than one phi_i or
/// no scored row has a partner.
const RealScore* mirror_floor_of(const RealCase& rc, const std::string& key) {
  const auto it = rc.mirror_floor.find(key);
  return it == rc.mirror_floor.end() || it->second.rows == 0 ? nullptr : &it->second;
}

/// The score of a run the mirror floor is read against: the held-out rows, or the training rows
/// of "full" (where the floor is on every kept row).
double floor_comparable(const RealRun* run, const std::string& key, bool log) {
  if (run == nullptr || run->failed) return std::numeric_limits<double>::infinity();
  const RealScore& score = key == "full" ? run->training : run->held;
  return log ? score.log : score.rel;
}

std::size_t index_of_method(const RealResults& r, const std::string& name) {
  for (std::size_t m = 0; m < r.methods.size(); ++m)
    if (r.methods[m].name == name) return m;
  return r.methods.size();
}

/// "median (min–max)" of finite values.
std::string spread_text(const std::vector<double>& values) {
  std::vector<double> finite;
  for (double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.empty()) return "—";
  const auto [low, high] = std::minmax_element(finite.begin(), finite.end());
  return format("%.3f (%.3f–%.3f)", median_finite(finite), *low, *high);
}

/// The goals of issue 26 for one file and the first brdfmap method; std::nullopt where the
/// protocols that decide a goal were not run.
struct FileGoals {
  std::optional<bool> elevation, incidence, azimuth, training, cornell, below_b2_b3, rho_d,
      amplitude, isotropy;
  double worst_training = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::optional<bool>> all() const {
    return {elevation,   incidence, azimuth,   training, cornell,
            below_b2_b3, rho_d,     amplitude, isotropy};
  }
};

FileGoals evaluate_goals(const RealResults& r, std::size_t c) {
  FileGoals g;
  const std::size_t own = 0, b2 = index_of_method(r, "B2"), b3 = index_of_method(r, "B3");
  const RealCase& rc = r.cases[c];
  // Why: the RGL files are scattered goniometer measurements too; their goals are Cornell's.
  const bool cornell =
      rc.file.instrument == Instrument::cornell || rc.file.instrument == Instrument::rgl;
  double worst_training = -1.0, worst_amplitude = -1.0, lowest_ratio = INFINITY;
  bool any_held = false, below = true, cornell_ok = true;
  for (const RealProtocol* p : r.protocols_of(rc.file.instrument)) {
    const RealRun* run = r.find(c, p->key, own);
    if (run == nullptr) continue;
    const double train = run->failed ? INFINITY : run->training.log;
    worst_training = std::max(worst_training, train);
    if (std::isfinite(run->max_amplitude))
      worst_amplitude = std::max(worst_amplitude, run->max_amplitude);
    if (std::isfinite(run->rho_d_floor_ratio))
      lowest_ratio = std::min(lowest_ratio, run->rho_d_floor_ratio);
    if (p->key == "full") {
      if (std::isfinite(run->isotropy_spread))
        g.isotropy = run->isotropy_spread <= kIsotropySpreadGoal;
      continue;
    }
    any_held = true;
    const RealScore& base = rc.baseline.at(p->key);
    const double log = held_value(run, true), rel = held_value(run, false);
    if (p->key == "a") g.elevation = log <= 1.5 * base.log;
    if (p->key == "b") g.incidence = log <= base.log && rel <= base.rel;
    if (p->key == "c") g.azimuth = log <= 1.5 * base.log && rel <= 1.5 * base.rel;
    if (cornell) cornell_ok = cornell_ok && log <= base.log && rel <= base.rel;
    for (std::size_t other : {b2, b3}) {
      const RealRun* o = r.find(c, p->key, other);
      if (o != nullptr) below = below && log < held_value(o, true) && rel < held_value(o, false);
    }
  }
  if (worst_training >= 0.0) {
    g.worst_training = worst_training;
    g.training = worst_training <= (cornell ? kCornellTrainingGoal : kMiniDiffTrainingGoal);
  }
  if (cornell && any_held) g.cornell = cornell_ok;
  if (any_held && b2 < r.methods.size()) g.below_b2_b3 = below;
  if (std::isfinite(lowest_ratio)) g.rho_d = lowest_ratio >= kRhoDFloorGoal;
  if (worst_amplitude >= 0.0) g.amplitude = worst_amplitude <= 1.0 + 1e-12;
  return g;
}

std::string goal_cell(const std::optional<bool>& goal) {
  if (!goal) return "—";
  return *goal ? "met" : "**missed**";
}

std::string method_label(const RealResults& r, std::size_t m) {
  return r.methods[m].brdfmap ? "brdfmap " + r.methods[m].name : r.methods[m].name;
}

std::string protocol_table(const RealResults& r, const RealProtocol& p) {
  const std::size_t b2 = index_of_method(r, "B2"), b3 = index_of_method(r, "B3");
  MarkdownTable table({"file", "log", "rel", p.baseline_name + " log", "rel ", "mirror floor log",
                       "floor rel", "B2 log", "B2 rel", "B3 log", "B3 rel", "train log", "max F",
                       "isotropy", "fit s", "note"});
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    const RealRun* own = r.find(c, p.key, 0);
    if (own == nullptr || r.cases[c].file.instrument != p.instrument) continue;
    const RealScore& base = r.cases[c].baseline.at(p.key);
    auto pair = [&](std::size_t m) -> std::vector<std::string> {
      const RealRun* o = r.find(c, p.key, m);
      if (o == nullptr) return {"—", "—"};
      if (o->failed) return {"fail", "fail"};
      return {number(o->held.log), number(o->held.rel)};
    };
    std::vector<std::string> row{r.cases[c].file.name};
    for (const std::string& s : pair(0)) row.push_back(s);
    row.push_back(number(base.log));
    row.push_back(number(base.rel));
    const RealScore* mirror = mirror_floor_of(r.cases[c], p.key);
    row.push_back(mirror != nullptr ? floor_number(mirror->log) : "—");
    row.push_back(mirror != nullptr ? floor_number(mirror->rel) : "—");
    for (const std::string& s : pair(b2)) row.push_back(s);
    for (const std::string& s : pair(b3)) row.push_back(s);
    row.push_back(own->failed ? "fail" : number(own->training.log));
    row.push_back(number(own->max_amplitude));
    row.push_back(number(own->isotropy_spread));
    row.push_back(seconds_text(own->fit_seconds));
    row.push_back(own->note);
    table.add_row(row);
  }
  return table.str();
}

std::string full_table(const RealResults& r, const RealProtocol& p) {
  MarkdownTable table({"file", "train log", "train rel", "mirror floor log", "floor rel", "rho_d",
                       "measured floor (pi x 5th pct)", "max F", "isotropy spread (goal)", "fit s",
                       "note"});
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    const RealRun* own = r.find(c, p.key, 0);
    if (own == nullptr || r.cases[c].file.instrument != p.instrument) continue;
    const Rgb& d = own->rho_d;
    const Rgb& f = r.cases[c].floor;
    const RealScore* mirror = mirror_floor_of(r.cases[c], p.key);
    table.add_row({r.cases[c].file.name, number(own->training.log), number(own->training.rel),
                   mirror != nullptr ? floor_number(mirror->log) : "—",
                   mirror != nullptr ? floor_number(mirror->rel) : "—",
                   format("%.4f %.4f %.4f", d[0], d[1], d[2]),
                   format("%.4f %.4f %.4f", f[0], f[1], f[2]), number(own->max_amplitude),
                   format("%.4f", own->isotropy_spread), seconds_text(own->fit_seconds),
                   own->note});
  }
  return table.str();
}

/// Per file and brdfmap preset: what accuracy costs in time (the headline score of each
/// protocol and the mean seconds per fit).
std::string preset_table(const RealResults& r) {
  std::vector<std::string> header{"file"};
  std::vector<std::size_t> presets;
  for (std::size_t m = 0; m < r.methods.size(); ++m) {
    if (!r.methods[m].brdfmap) continue;
    presets.push_back(m);
    header.push_back(r.methods[m].name);
  }
  MarkdownTable table(header);
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    std::vector<std::string> row{r.cases[c].file.name};
    for (std::size_t m : presets) {
      std::string cell;
      double seconds = 0.0;
      int fits = 0;
      for (const RealProtocol* p : r.protocols_of(r.cases[c].file.instrument)) {
        const RealRun* run = r.find(c, p->key, m);
        if (run == nullptr) continue;
        seconds += run->fit_seconds;
        fits += run->fits;
        if (p->key == "full") continue;
        cell += (cell.empty() ? "" : " · ") + p->key + " " + number(held_value(run, true)) + "/" +
                number(held_value(run, false));
      }
      row.push_back(cell + format(" (%.2f s/fit)", fits > 0 ? seconds / fits : 0.0));
    }
    table.add_row(row);
  }
  return table.str();
}

/// Medians and ranges over files of every method's held-out and training scores.
std::string summary_table(const RealResults& r) {
  MarkdownTable table({"instrument", "protocol", "method", "files", "held-out log", "held-out rel",
                       "training log", "fit CPU s per file"});
  for (Instrument instrument : {Instrument::mini_diff, Instrument::cornell, Instrument::rgl}) {
    for (const RealProtocol* p : r.protocols_of(instrument)) {
      auto collect = [&](std::size_t m, std::vector<double>& log, std::vector<double>& rel,
                         std::vector<double>& train, std::vector<double>& seconds) {
        for (std::size_t c = 0; c < r.cases.size(); ++c) {
          const RealRun* o = r.find(c, p->key, m);
          if (o == nullptr || r.cases[c].file.instrument != instrument) continue;
          log.push_back(o->failed ? INFINITY : o->held.log);
          rel.push_back(o->failed ? INFINITY : o->held.rel);
          train.push_back(o->failed ? INFINITY : o->training.log);
          seconds.push_back(o->fit_seconds);
        }
      };
      for (std::size_t m = 0; m < r.methods.size(); ++m) {
        std::vector<double> log, rel, train, seconds;
        collect(m, log, rel, train, seconds);
        if (log.empty()) continue;
        table.add_row({to_string(instrument), p->key, method_label(r, m), format("%zu", log.size()),
                       spread_text(log), spread_text(rel), spread_text(train),
                       spread_text(seconds)});
      }
      std::vector<double> floor_log, floor_rel;
      for (std::size_t c = 0; c < r.cases.size(); ++c) {
        if (r.cases[c].file.instrument != instrument || r.find(c, p->key, 0) == nullptr) continue;
        if (const RealScore* mirror = mirror_floor_of(r.cases[c], p->key)) {
          floor_log.push_back(mirror->log);
          floor_rel.push_back(mirror->rel);
        }
      }
      // Why the columns: the floor of "full" is on its training rows, read against training log.
      if (!floor_log.empty() && p->key == "full") {
        table.add_row({to_string(instrument), p->key, kMirrorFloorLabel,
                       format("%zu", floor_log.size()), "—", "—", spread_text(floor_log), "—"});
      }
      if (p->key == "full") continue;
      std::vector<double> log, rel;
      for (std::size_t c = 0; c < r.cases.size(); ++c) {
        if (r.cases[c].file.instrument != instrument || r.find(c, p->key, 0) == nullptr) continue;
        log.push_back(r.cases[c].baseline.at(p->key).log);
        rel.push_back(r.cases[c].baseline.at(p->key).rel);
      }
      if (!log.empty()) {
        table.add_row({to_string(instrument), p->key, p->baseline_name, format("%zu", log.size()),
                       spread_text(log), spread_text(rel), "—", "—"});
      }
      if (!floor_log.empty()) {
        table.add_row({to_string(instrument), p->key, kMirrorFloorLabel,
                       format("%zu", floor_log.size()), spread_text(floor_log),
                       spread_text(floor_rel), "—", "—"});
      }
    }
  }
  return table.str();
}

/// Whether every case of the run is an RGL file: such a run is the report's RGL section, with
/// the goals of issue 27 (the goniometer goals applied to the RGL files).
bool rgl_only(const RealResults& r) {
  if (r.cases.empty()) return false;
  for (const RealCase& c : r.cases)
    if (c.file.instrument != Instrument::rgl) return false;
  return true;
}

/// One line per protocol with a mirror floor: on how many files the first brdfmap method's
/// score is within 1.5x and 2x of the floor, in log and in rel (the held-out rows; the training
/// rows for "full"). A reference beside the goals, not a goal.
std::string mirror_floor_lines(const RealResults& r) {
  std::string out;
  for (Instrument instrument : {Instrument::mini_diff, Instrument::cornell, Instrument::rgl}) {
    for (const RealProtocol* p : r.protocols_of(instrument)) {
      int files = 0;
      int within[2][2] = {{0, 0}, {0, 0}};  // [log, rel][1.5x, 2x]
      std::vector<double> floor_log, floor_rel;
      for (std::size_t c = 0; c < r.cases.size(); ++c) {
        const RealRun* run = r.find(c, p->key, 0);
        const RealScore* mirror = mirror_floor_of(r.cases[c], p->key);
        if (r.cases[c].file.instrument != instrument || run == nullptr || mirror == nullptr)
          continue;
        ++files;
        floor_log.push_back(mirror->log);
        floor_rel.push_back(mirror->rel);
        for (int metric = 0; metric < 2; ++metric) {
          const double own = floor_comparable(run, p->key, metric == 0);
          const double floor = metric == 0 ? mirror->log : mirror->rel;
          if (own <= 1.5 * floor) ++within[metric][0];
          if (own <= 2.0 * floor) ++within[metric][1];
        }
      }
      if (files == 0) continue;
      out += format(
          "- Mirror floor (a reference, not a goal), %s, %s (%s) %s: %s log within 1.5x of the "
          "floor on %d of %d files, within 2x on %d; rel within 1.5x on %d, within 2x on %d "
          "(floor median log %s, rel %s).\n",
          method_label(r, 0).c_str(), to_string(instrument), p->key.c_str(), p->name.c_str(),
          p->key == "full" ? "training rows'" : "held-out", within[0][0], files, within[0][1],
          within[1][0], within[1][1], floor_number(median_finite(floor_log)).c_str(),
          floor_number(median_finite(floor_rel)).c_str());
    }
  }
  return out;
}

/// One line per held-out protocol whose held-out rows reach theta_i = 0 with rings the training
/// rows share (the azimuth gap): the normal-incidence ring references (real_ring_reference.h)
/// against the protocol's goal, and brdfmap's rel against the training rows' ring means.
std::string ring_reference_lines(const RealResults& r) {
  std::string out;
  for (const RealProtocol* p : r.protocols_of(Instrument::mini_diff)) {
    if (p->key != "c") continue;  // the goal's factor below is (c)'s: log and rel within 1.5x
    int files = 0, training_met = 0, floor_met = 0, own_within = 0;
    std::vector<double> training_rel, floor_rel;
    for (std::size_t c = 0; c < r.cases.size(); ++c) {
      const RealCase& rc = r.cases[c];
      const RealRun* run = r.find(c, p->key, 0);
      const auto base = rc.baseline.find(p->key);
      const auto trained = rc.ring_training.find(p->key);
      const auto floor = rc.ring_floor.find(p->key);
      if (run == nullptr || base == rc.baseline.end() || trained == rc.ring_training.end() ||
          floor == rc.ring_floor.end() || trained->second.rows == 0)
        continue;
      ++files;
      auto meets = [&](const RealScore& s) {
        return s.log <= 1.5 * base->second.log && s.rel <= 1.5 * base->second.rel;
      };
      training_met += meets(trained->second);
      floor_met += meets(floor->second);
      own_within += run->held.rel <= 1.1 * trained->second.rel;
      training_rel.push_back(trained->second.rel);
      floor_rel.push_back(floor->second.rel);
    }
    if (files == 0) continue;
    out += format(
        "- Normal-incidence ring (a reference, not a goal), mini-diff (%s) %s: every held-out row at theta_i = 0 "
        "predicted by its ring's mean (same theta_s; what an isotropic model predicts there), every other held-out "
        "row counted exact. From the training rows' ring means, the value an isotropic fit that reproduces its "
        "training rows there predicts, the goal (log and rel within 1.5x of linear-in-phi) holds on %d of %d "
        "files (median rel %s); from the held-out rows' own means, the least any isotropic model reaches, on %d "
        "(median rel %s). %s's rel is within 1.1x of the training rows' reference on %d files.\n",
        p->key.c_str(), p->name.c_str(), training_met, files, floor_number(median_finite(training_rel)).c_str(),
        floor_met, floor_number(median_finite(floor_rel)).c_str(), method_label(r, 0).c_str(), own_within);
  }
  return out;
}

/// One line per Mini-Diff held-out protocol: the protocol's goal and the medians on the held-out
/// rows outside the rows the fit's wavelength-column check flags in the whole file
/// (table/channel_artifact.h). A reference beside the goals, not a goal: the goals count every
/// row, the artifact's too (the clamp copies it; a fit leaves it out).
std::string artifact_lines(const RealResults& r) {
  std::string out;
  for (const RealProtocol* p : r.protocols_of(Instrument::mini_diff)) {
    if (p->key == "full") continue;
    // The goal's factor on the baseline and whether rel counts: (a) log within 1.5x, (b) both at
    // or below, (c) both within 1.5x.
    const double factor = p->key == "b" ? 1.0 : 1.5;
    const bool with_rel = p->key != "a";
    int files = 0, met = 0, flagged_files = 0;
    std::vector<double> own_log, own_rel, base_log, base_rel, flagged;
    for (std::size_t c = 0; c < r.cases.size(); ++c) {
      const RealCase& rc = r.cases[c];
      const RealRun* run = r.find(c, p->key, 0);
      const auto base = rc.baseline_outside_artifact.find(p->key);
      if (rc.file.instrument != Instrument::mini_diff || run == nullptr || base == rc.baseline_outside_artifact.end())
        continue;
      ++files;
      if (!rc.artifact_rows.empty()) ++flagged_files;
      flagged.push_back(static_cast<double>(rc.artifact_rows.size()));
      const RealScore& own = run->held_outside_artifact;
      own_log.push_back(own.log);
      own_rel.push_back(own.rel);
      base_log.push_back(base->second.log);
      base_rel.push_back(base->second.rel);
      if (own.log <= factor * base->second.log && (!with_rel || own.rel <= factor * base->second.rel)) ++met;
    }
    if (files == 0) continue;
    out += format(
        "- Outside the instrument's column (a reference, not a goal), %s, %s %s: the goal holds on %d of %d files "
        "on the held-out rows outside the samples the fit's wavelength-column check flags in the whole file "
        "(on %d files, median %.0f samples); brdfmap median log %s, rel %s against the baseline's %s, %s.\n",
        method_label(r, 0).c_str(), p->key.c_str(), p->name.c_str(), met, files, flagged_files,
        median_finite(flagged), floor_number(median_finite(own_log)).c_str(),
        floor_number(median_finite(own_rel)).c_str(), floor_number(median_finite(base_log)).c_str(),
        floor_number(median_finite(base_rel)).c_str());
  }
  // The training-rows goal on the same terms: the worst Mini-Diff protocol's training log per
  // file, outside the flagged samples (the fit was given them and left them out).
  int files = 0, met = 0;
  std::vector<double> worst_outside;
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    if (r.cases[c].file.instrument != Instrument::mini_diff) continue;
    double worst = -1.0;
    for (const RealProtocol* p : r.protocols_of(Instrument::mini_diff)) {
      if (const RealRun* run = r.find(c, p->key, 0)) worst = std::max(worst, run->training_outside_artifact.log);
    }
    if (worst < 0.0) continue;
    ++files;
    worst_outside.push_back(worst);
    if (worst <= 0.2) ++met;
  }
  if (files > 0) {
    out += format(
        "- Outside the instrument's column (a reference, not a goal), %s, training rows: the worst protocol's "
        "log <= 0.2 on %d of %d Mini-Diff files outside the flagged samples (median %s).\n",
        method_label(r, 0).c_str(), met, files, floor_number(median_finite(worst_outside)).c_str());
  }
  return out;
}

std::string goals_section(const RealResults& r) {
  const bool rgl = rgl_only(r);
  MarkdownTable table(
      rgl ? std::vector<std::string>{"file", "training log", "<= baseline", "< B2, B3",
                                     "rho_d >= 25 % floor", "F <= 1", "isotropic 1 %", "met"}
          : std::vector<std::string>{"file", "(a) log <= 1.5x clamp", "(b) <= nearest",
                                     "(c) <= 1.5x linear", "training log", "Cornell <= baseline",
                                     "< B2, B3", "rho_d >= 25 % floor", "F <= 1", "isotropic 1 %",
                                     "met"});
  const char* const labels_rgl[] = {
      "(a) elevation", "(b) incidence", "(c) azimuth gap",
      "training rows: the worst protocol's log <= 0.3 (as for Cornell)",
      "RGL: every protocol's log and rel <= the nearest-sample baseline's",
      "every held-out protocol's log and rel below B2's and B3's",
      "no rho_d channel below 25 % of the measured floor (pi x 5th percentile), any fit",
      "no F above 1 in any fit",
      "the full fit isotropic under rotation about the normal, spread <= 1 %",
  };
  const char* const labels_goniometer[] = {
      "(a) elevation: log <= 1.5x the clamp's",
      "(b) incidence: log and rel <= nearest theta_i's",
      "(c) azimuth gap: log and rel <= 1.5x linear-in-phi's",
      "training rows: the worst protocol's log <= 0.2 (Mini-Diff) / 0.3 (Cornell)",
      "Cornell: every protocol's log and rel <= the nearest-sample baseline's",
      "every held-out protocol's log and rel below B2's and B3's",
      "no rho_d channel below 25 % of the measured floor (pi x 5th percentile), any fit",
      "no F above 1 in any fit",
      "the full fit isotropic under rotation about the normal, spread <= 1 %",
  };
  const char* const* labels = rgl ? labels_rgl : labels_goniometer;
  const char* prefix = rgl ? "- Goal (issue 27), RGL data" : "- Goal (issue 26), real data";
  std::vector<int> met(9, 0), total(9, 0);
  std::vector<std::string> misses(9), hits(9);
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    const FileGoals g = evaluate_goals(r, c);
    const std::vector<std::optional<bool>> all = g.all();
    std::vector<std::string> row{r.cases[c].file.name};
    int file_met = 0, file_total = 0;
    // Why: the RGL section has no Mini-Diff protocol, so no (a), (b), (c) columns.
    for (std::size_t k = rgl ? 3 : 0; k < all.size(); ++k) {
      std::string cell = goal_cell(all[k]);
      if (k == 3 && all[k]) cell = number(g.worst_training) + (*all[k] ? "" : " **missed**");
      row.push_back(cell);
      if (!all[k]) continue;
      ++total[k];
      ++file_total;
      if (*all[k]) {
        ++met[k];
        ++file_met;
        hits[k] += (hits[k].empty() ? "" : ", ") + r.cases[c].file.name;
      } else {
        misses[k] += (misses[k].empty() ? "" : ", ") + r.cases[c].file.name;
      }
    }
    row.push_back(format("%d of %d", file_met, file_total));
    table.add_row(row);
  }
  std::string out;
  for (std::size_t k = 0; k < 9; ++k) {
    if (total[k] == 0) {
      // Why: the Mini-Diff goals have no protocol on the RGL files; saying so would be noise.
      if (rgl && k < 3) continue;
      out += format("%s: %s: **not measured** (its protocols were not run)\n", prefix, labels[k]);
      continue;
    }
    // Why: the shorter list names the files (most goals are missed on most files today).
    std::string which;
    if (met[k] != total[k]) {
      which = met[k] * 2 < total[k]
                  ? " Met on: " + (hits[k].empty() ? std::string("none") : hits[k]) + "."
                  : " Missed on: " + misses[k] + ".";
    }
    out += format("%s, %s: %s, %d of %d files: %s%s\n", prefix, method_label(r, 0).c_str(), labels[k], met[k], total[k],
                  goal_word(met[k] == total[k]), which.c_str());
  }
  return out + mirror_floor_lines(r) + ring_reference_lines(r) + artifact_lines(r) + "\n" + table.str();
}

}  // namespace

std::vector<const RealProtocol*> RealResults::protocols_of(Instrument instrument) const {
  std::vector<const RealProtocol*> out;
  for (const RealProtocol& p : real_protocols()) {
    if (p.instrument == instrument &&
        std::find(protocols.begin(), protocols.end(), p.key) != protocols.end())
      out.push_back(&p);
  }
  return out;
}

std::string console_table(const RealResults& r) {
  const std::size_t b2 = index_of_method(r, "B2"), b3 = index_of_method(r, "B3");
  int width = 7;
  for (const RealMethod& m : r.methods) width = std::max(width, static_cast<int>(m.name.size()));
  std::string out =
      format("%-12s %-4s %-*s %7s %7s | %-7s %7s %7s | %7s %7s | %7s %7s | %7s %7s | %6s %6s %s\n",
             "file", "prot", width, "method", "log", "rel", "base", "log", "rel", "floor", "rel",
             "B2 log", "rel", "B3 log", "rel", "train", "cpu s", "note");
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    for (const RealProtocol* p : r.protocols_of(r.cases[c].file.instrument)) {
      for (std::size_t m = 0; m < r.methods.size(); ++m) {
        const RealRun* run = r.find(c, p->key, m);
        if (run == nullptr || !r.methods[m].brdfmap) continue;
        const bool held = p->key != "full";
        auto other = [&](std::size_t k, bool log) {
          const RealRun* o = r.find(c, p->key, k);
          return o == nullptr || !held ? std::string("—") : number(held_value(o, log));
        };
        const RealScore base = held ? r.cases[c].baseline.at(p->key) : RealScore{};
        // The mirror floor of "full" is on its training rows: it reads against "train".
        const RealScore* mirror = mirror_floor_of(r.cases[c], p->key);
        const RealScore floor = mirror != nullptr ? *mirror : RealScore{};
        std::string note = run->note;
        note = format("iso %.3f maxF %.2f ", run->isotropy_spread, run->max_amplitude) + note;
        out += format(
            "%-12s %-4s %-*s %7s %7s | %-7.7s %7s %7s | %7s %7s | %7s %7s | %7s %7s | %6s %6s %s\n",
            r.cases[c].file.name.c_str(), p->key.c_str(), width, r.methods[m].name.c_str(),
            held ? number(held_value(run, true)).c_str() : "—",
            held ? number(held_value(run, false)).c_str() : "—", p->baseline_name.c_str(),
            number(base.log).c_str(), number(base.rel).c_str(), floor_number(floor.log).c_str(),
            floor_number(floor.rel).c_str(), other(b2, true).c_str(), other(b2, false).c_str(),
            other(b3, true).c_str(), other(b3, false).c_str(), number(run->training.log).c_str(),
            seconds_text(run->fit_seconds).c_str(), note.c_str());
      }
    }
  }
  out += "\nmedians over files (min-max):\n";
  out += summary_table(r);
  out += "\n";
  out += goals_section(r);
  out +=
      format("\n%zu files, %d threads, %.1f s wall\n", r.cases.size(), r.threads, r.wall_seconds);
  return out;
}

std::map<std::string, std::string> csv_files(const RealResults& r) {
  std::map<std::string, std::string> out;
  for (Instrument instrument : {Instrument::mini_diff, Instrument::cornell, Instrument::rgl}) {
    for (const RealProtocol* p : r.protocols_of(instrument)) {
      std::string csv =
          "file,family,instrument,protocol,method,held_out_rows,training_rows,log,rel,holes,"
          "training_log,training_rel,fits,fit_cpu_seconds,fit_wall_seconds,failed,max_amplitude,"
          "rho_d_floor_ratio,isotropy_spread,note\n";
      bool any = false;
      for (std::size_t c = 0; c < r.cases.size(); ++c) {
        const RealCase& rc = r.cases[c];
        if (rc.file.instrument != instrument || r.find(c, p->key, 0) == nullptr) continue;
        any = true;
        const std::string head = csv_field(rc.file.name) + "," + csv_field(rc.file.family) + "," +
                                 to_string(instrument) + "," + p->key + ",";
        for (std::size_t m = 0; m < r.methods.size(); ++m) {
          const RealRun* run = r.find(c, p->key, m);
          if (run == nullptr) continue;
          csv += head + csv_field(method_label(r, m)) +
                 format(",%zu,%zu,%.6g,%.6g,%zu,%.6g,%.6g,%d,%.4g,%.4g,%d,%.6g,%.6g,%.6g,",
                        run->held.rows, run->training.rows, run->held.log, run->held.rel,
                        run->held.holes, run->training.log, run->training.rel, run->fits,
                        run->fit_seconds, run->fit_wall_seconds, run->failed ? 1 : 0,
                        run->max_amplitude, run->rho_d_floor_ratio, run->isotropy_spread) +
                 csv_field(run->note) + "\n";
        }
        // The mirror floor: on the held-out rows, or as training rows for "full"; `holes` are
        // the rows without a mirror partner.
        if (const RealScore* mirror = mirror_floor_of(rc, p->key)) {
          csv +=
              head + "mirror floor" +
              (p->key == "full" ? format(",0,%zu,nan,nan,%zu,%.6g,%.6g,0,0,0,0,nan,nan,nan,",
                                         mirror->rows, mirror->holes, mirror->log, mirror->rel)
                                : format(",%zu,0,%.6g,%.6g,%zu,nan,nan,0,0,0,0,nan,nan,nan,",
                                         mirror->rows, mirror->log, mirror->rel, mirror->holes)) +
              "\n";
        }
        if (p->key == "full") continue;
        const RealScore& base = rc.baseline.at(p->key);
        csv += head + csv_field(p->baseline_name) +
               format(",%zu,0,%.6g,%.6g,%zu,nan,nan,0,0,0,0,nan,nan,nan,", base.rows, base.log,
                      base.rel, base.holes) +
               "\n";
      }
      if (!any) continue;
      std::string name = p->name;
      std::replace(name.begin(), name.end(), ' ', '_');
      std::replace(name.begin(), name.end(), '-', '_');
      out[format("real_%s_%s_%s.csv", instrument == Instrument::mini_diff ? "minidiff" : to_string(instrument),
                 p->key.c_str(), name.c_str())] = csv;
    }
  }
  return out;
}

namespace {

/// What the mirror floor is, for both sections' introductions.
constexpr const char* kMirrorFloorText =
    "The mirror floor (best symmetric) is not a baseline (it reads the held-out values "
    "themselves): on a table with one phi_i it predicts each scored row from the row and its "
    "mirror partner (same incidence, phi_s' = 2 phi_i - phi_s within 0.05 deg, observed and "
    "kept), per channel sqrt((m + 1e-3)(m' + 1e-3)) - 1e-3, the one value that minimises the "
    "pair's summed squared log error: no mirror-symmetric (reciprocal isotropic or "
    "plane-symmetric) model has a lower mean log error over a row and its partner together, so "
    "its log is the least a symmetric model reaches on those rows (in (c) the partners are "
    "training rows: beating it on a held-out row means missing the partner by more); its rel is "
    "that value's rel. Rows without a partner (in the plane of incidence, or the mirror image not "
    "measured) are left out of it. Held-out rows; for `full` every kept row, read against the "
    "training log. ";

/// The protocol tables of every instrument of the run; none for a protocol no file of the run
/// has (the goniometer section, run without the RGL files, has no RGL tables).
std::string protocol_tables(const RealResults& r) {
  std::string out;
  for (Instrument instrument : {Instrument::mini_diff, Instrument::cornell, Instrument::rgl}) {
    for (const RealProtocol* p : r.protocols_of(instrument)) {
      bool any = false;
      for (std::size_t c = 0; c < r.cases.size(); ++c)
        any = any || (r.cases[c].file.instrument == instrument && r.find(c, p->key, 0) != nullptr);
      if (!any) continue;
      out += format("### %s (%s) %s: %s\n\n", to_string(instrument), p->key.c_str(),
                    p->name.c_str(), p->description.c_str());
      out += (p->key == "full" ? full_table(r, *p) : protocol_table(r, *p)) + "\n";
    }
  }
  return out;
}

/// The report's section of the RGL files (issue 27), run on its own.
std::string rgl_markdown_section(const RealResults& r) {
  std::string out = "## Real measurements: RGL tensor files (bench/real)\n\n";
  out += format(
      "Section `bench_real --instruments rgl` (bench/real/README.md): %zu RGL development files "
      "(isotropic, one phi_i) read with the project's RGL reader (one sample per value-grid node "
      "and theta_i slice; the padded 90 deg slice and the below-horizon nodes are missing), each "
      "protocol fitted with `fit_brdf(table, options)` on its training rows (the other rows marked "
      "missing) and scored on its held-out rows with the same `log` and `rel` as the goniometer "
      "files; baselines as for Cornell (the nearest outgoing sample, azimuth relative to phi_i, at "
      "the neighbouring training incidence(s)); B2 and B3 fitted on the same training rows. %s"
      "Fit times are CPU seconds of one fit's thread, %d fits at a time on a shared machine. Run "
      "time %.0f s.\n\n",
      r.cases.size(), kMirrorFloorText, r.threads, r.wall_seconds);
  out += "### Goals per file (" + method_label(r, 0) + ")\n\n" + goals_section(r) + "\n";
  out += "### Medians and ranges over files\n\n" + summary_table(r) + "\n";
  return out + protocol_tables(r);
}

}  // namespace

std::string markdown_section(const RealResults& r) {
  if (rgl_only(r)) return rgl_markdown_section(r);
  std::string out = "## Real measurements (bench/real)\n\n";
  out += format(
      "Section `bench_real` (bench/real/README.md): %zu development files read with the project's "
      "ASTM reader (Mini-Diff value columns %s, i.e. the 465/525/630 nm columns in file order as "
      "the three channels; Cornell's 31 bands mapped to linear sRGB, the same mapping for the fit "
      "and the measurement), each protocol fitted with `fit_brdf(table, options)` on its training "
      "rows (the other rows marked missing) and scored on its held-out rows: `log` = RMS of "
      "ln((f + 1e-3) / (m + 1e-3)), `rel` = cos theta_i-weighted relative RMS, f and m clamped at "
      "0. "
      "B2 and B3 fitted on the same training rows. %sFit times are CPU seconds of one fit's thread "
      "(summed over the folds of the 5-fold CV; the CSVs have wall seconds too), %d fits at a time "
      "on a shared machine. `max F` is the "
      "largest amplitude over channels and angles, `isotropy` the spread of the fit under rotation "
      "about the normal on every kept row (the goal reads the full fit's). Run time %.0f s.\n\n",
      r.cases.size(), r.channels.c_str(), kMirrorFloorText, r.threads, r.wall_seconds);
  out += "### Goals per file (" + method_label(r, 0) + ")\n\n" + goals_section(r) + "\n";
  out += "### Medians and ranges over files\n\n" + summary_table(r) + "\n";
  out += "### Presets per file: held-out log/rel per protocol, mean CPU seconds per fit\n\n" +
         preset_table(r) + "\n";
  return out + protocol_tables(r);
}

}  // namespace brdfmap::bench
