// Running the real-data section: a development file loaded with its protocols' folds and
// baselines (RealCase), and one method (brdfmap with some options, B2 or B3) run on one
// protocol of one file (run_real_method). Every fit goes through the library's public entry
// points: fit_brdf(table, options) and FittedBrdf, fit_tabulated_ndf and fit_ggx_baseline.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "fit/fit_options.h"
#include "formats/channel_mode.h"
#include "real/real_files.h"
#include "real/real_protocols.h"
#include "real/real_scoring.h"

namespace brdfmap::bench {

/// One development file read and split.
struct RealCase {
  RealFile file;
  std::string path;
  BrdfTable table;
  std::vector<std::size_t> kept;                       ///< kept_rows()
  Rgb floor{0.0, 0.0, 0.0};                            ///< measured_floor() of the kept rows
  std::map<std::string, std::vector<RealFold>> folds;  ///< by protocol key
  std::map<std::string, RealScore> baseline;           ///< the protocol's baseline, by key
  /// The mirror floor (real_mirror_floor.h) by protocol key, on the held-out rows ("full": on
  /// every kept row); none on a table with more than one phi_i.
  std::map<std::string, RealScore> mirror_floor;
  /// The rows the fit's wavelength-column check flags in the whole file (table/channel_artifact.h),
  /// sorted, and the protocol's baseline on the held-out rows outside them (a reference: where
  /// the scores stand on what the instrument measured as reflectance).
  std::vector<std::size_t> artifact_rows;
  std::map<std::string, RealScore> baseline_outside_artifact;
  /// The normal-incidence ring references (real_ring_reference.h) by protocol key, where held-out
  /// rows lie at theta_i = 0: the training rows' ring means, and the held-out rows' own (a floor).
  std::map<std::string, RealScore> ring_training;
  std::map<std::string, RealScore> ring_floor;
};

/// Reads `path` with the project's reader (ASTM; Mini-Diff value columns as `mini_diff_channels`
/// says, Cornell spectra mapped to linear sRGB) and splits it for `protocol_keys`.
RealCase load_real_case(const RealFile& file, const std::string& path,
                        const std::vector<std::string>& protocol_keys,
                        ChannelMode mini_diff_channels, std::uint64_t seed);

/// A method of the section.
struct RealMethod {
  std::string name;  ///< "default", "default+amplitude=bounded", "B2", "B3"
  bool brdfmap = true;
  bool b2 = false;                ///< brdfmap false: B2 (true) or B3 (false)
  FitOptions options;             ///< brdfmap only
  bool keep_predictions = false;  ///< fill RealRun::predictions (for --dump)
};

/// What one method did on one protocol of one file (scores pooled over the folds).
struct RealRun {
  RealScore held;
  RealScore training;
  RealScore held_outside_artifact;      ///< held, without RealCase::artifact_rows
  RealScore training_outside_artifact;  ///< training, without RealCase::artifact_rows
  int fits = 0;
  double fit_seconds = 0.0;       ///< CPU seconds of the fits' thread, summed over the folds
  double fit_wall_seconds = 0.0;  ///< wall seconds of the same
  bool failed = false;
  std::string note;  ///< failure reason, or the status when not converged
  // brdfmap only:
  double max_amplitude =
      std::numeric_limits<double>::quiet_NaN();  ///< max F over folds, channels, angles
  double rho_d_floor_ratio = std::numeric_limits<double>::quiet_NaN();  ///< min rho_d_c / floor_c
  /// isotropy_spread() of the fits on every kept row (the largest over the folds).
  double isotropy_spread = std::numeric_limits<double>::quiet_NaN();
  Rgb rho_d{0.0, 0.0, 0.0};  ///< of the first fold
  /// (row, prediction) of every held-out row, when RealMethod::keep_predictions.
  std::vector<std::pair<std::size_t, Rgb>> predictions;
};

/// Runs `method` on every fold of `protocol_key`: fit on the training rows, score the held-out
/// and the training rows. Never throws for a failed fit (RealRun::failed).
RealRun run_real_method(const RealCase& real_case, const std::string& protocol_key,
                        const RealMethod& method);

}  // namespace brdfmap::bench
