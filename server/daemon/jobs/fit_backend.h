// The service's calls into the core, the JSON layer and the image layer, in one place so the
// HTTP handlers stay thin (parse -> call here -> serialise): reading uploads, validating fit
// options, running a fit, and everything derived from a finished fit (reconstructed tables,
// evaluation, previews, plots).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/jobs/job_manager.h"
#include "fit/fit_options.h"
#include "json/front_end_defaults.h"
#include "table/brdf_function.h"
#include "render/scene_light.h"
#include "table/brdf_table.h"
#include "table/table_interpolator.h"

namespace brdfmap {
// Forward declaration only: fitted_brdf.h brings Eigen, whose parameter names clash with the
// `_res` macro of <resolv.h> that httplib.h includes.
class FittedBrdf;
struct DistributionView;
}  // namespace brdfmap

namespace brdfmap::service {

/// How an upload is to be read.
struct UploadFormat {
  std::string format = "auto";      ///< auto|csv|json|utia|merl|astm
  std::string encoding = "linear";  ///< UTIA value encoding: linear|srgb|utia_scaled
  std::string source_name = "upload";
};

/// The fit option names accepted as query parameters of POST /v1/fits.
const std::vector<std::string>& fit_option_names();

/// Checks the format and encoding names; throws InvalidArgument listing the valid ones.
void validate_upload_format(const UploadFormat& format);

/// Parses an upload. Throws FormatError naming the source, the line or offset and the
/// expected form, InvalidArgument for a bad format or encoding name.
BrdfTable parse_upload(const std::string& bytes, const UploadFormat& format);

/// Fit options from query strings (names: fit_option_names()). Throws InvalidArgument
/// naming the parameter. M and N above `max_components` are rejected.
FitOptions fit_options_from_query(const std::map<std::string, std::string>& query,
                                  int max_components);

/// The upload of a stored job parsed as its record says (format, encoding, source name).
BrdfTable parse_job_upload(const JobRecord& record, const std::string& bytes);

/// Runs the fit of `record` on its parsed upload with progress reports, serialises fit.json.
FitOutcome run_fit_job(const JobRecord& record, const BrdfTable& table,
                       const JobProgressSink& progress, int max_components);

/// A finished fit, ready to evaluate (built once per job and cached by the service).
struct FittedModel {
  std::shared_ptr<const FittedBrdf> brdf;
  std::string result_json;
};

/// Builds the model from a stored fit.json. Throws std::runtime_error when it is unusable.
std::shared_ptr<const FittedModel> load_fitted_model(const std::string& result_json);

/// Regular grid in degrees for reconstructed tables.
struct GridRequest {
  double theta_step = kDefaultTableThetaStepDeg;
  double phi_step = kDefaultTablePhiStepDeg;
  double theta_max = kDefaultTableThetaMaxDeg;
};

/// The fitted BRDF sampled on a grid and written as csv, json or utia.
std::string reconstructed_table(const FittedModel& model, const std::string& format,
                                const GridRequest& grid);

/// reconstructed_table (csv or json) in pieces, for answers too large to be held whole: the
/// text of piece 0, 1, ..., pieces - 1 joined is reconstructed_table's text byte for byte. Each
/// piece holds the samples of a few consecutive incidences (theta_i, phi_i) of the grid, about
/// kTableSamplesPerPiece samples, the first one the text before the samples, the last one the
/// text after them.
class TablePieces {
 public:
  static constexpr std::size_t kTableSamplesPerPiece = 8192;
  TablePieces(std::shared_ptr<const FittedModel> model, const std::string& format, const GridRequest& grid);
  std::size_t pieces() const { return pieces_; }
  /// The text of piece `index` (< pieces()).
  std::string piece(std::size_t index) const;

 private:
  std::shared_ptr<const FittedModel> model_;
  int format_;  ///< TableFormat
  RegularGrid nodes_;
  std::string head_, tail_;  ///< the text before and after the samples
  std::size_t incidences_per_piece_ = 1, pieces_ = 1;
};

/// f_r at direction pairs (degrees: theta_i, phi_i, theta_o, phi_o): of the material, or with
/// `as_measured` as the instrument reads it (the fit's measured response applied).
std::vector<Rgb> evaluate_model(const FittedModel& model, const std::vector<std::array<double, 4>>& directions,
                                bool as_measured = false);

/// A preview request (every field validated by the handler).
struct PreviewRequest {
  std::vector<DirectionalLight> lights;
  int size = 256;
  double tangent_degrees = 0.0;
  std::string source = "fitted";  ///< measured|fitted|compare
  /// source=measured|compare: what a missing grid corner of the measured table does (the
  /// interpolator's rule; strict leaves the dropout holes).
  CornerRule measured_interp = CornerRule::strict;
  IncidenceRule incidence_interp = IncidenceRule::linear;  ///< between the upload's incidences
  double exposure = 0.0;
  bool exr = false;
  /// Render threads: 1 while other work runs (the service runs requests and fits in parallel);
  /// the caller gives a lone preview on an idle service more.
  int threads = 1;
};

/// The model document of a fit for clients that evaluate it themselves (the web viewer's
/// shader): json/viewer_model.h, serialised.
std::string viewer_model(const FittedModel& model);

/// PNG or EXR bytes of a sphere preview. `measured` is the job's upload (needed for
/// source=measured|compare). Throws ApiError 409 when the measured table cannot be rendered.
std::string render_preview(const FittedModel& model, const BrdfTable* measured,
                           const PreviewRequest& request);

/// PNG bytes of a plot: kind "distribution" (d and f heat maps) or "slices" (d and f along
/// theta_h at phi_h = 0 and 90 deg, and along phi_h at theta_h = 10 and 30 deg). `size` is
/// the width of one panel in pixels (height 2/3 of it).
std::string render_plot(const FittedModel& model, const BrdfTable& measured,
                        const std::string& kind, int size);

/// What the plots draw of a fit and its measured table: the observed distribution d beside the
/// fitted density f on the plot grid (render/distribution_view.h), about 100 KB whatever the
/// table's size, so it can be kept in place of the table (a MERL table is 93 MB of samples).
std::shared_ptr<const DistributionView> plot_view(const FittedModel& model, const BrdfTable& measured);
/// render_plot from a plot_view: the same bytes.
std::string render_plot(const DistributionView& view, const std::string& kind, int size);

/// A plot view as stored with a fit's results (the job's `plot_view` file), and whether the
/// measured table it was made from is gridded (what source=measured needs): a daemon that
/// restarted draws the plots and answers a measured preview of a scattered or MERL upload 409
/// from it, without parsing the upload (35 MB read, 93 MB of samples for a MERL file).
/// The doubles and counts as this machine holds them, after a header that names the format
/// and the byte order; about 100 KB for the plot grid.
std::string stored_plot_view(const DistributionView& view, bool gridded);
struct StoredPlotView {
  std::shared_ptr<const DistributionView> view;
  bool gridded = false;
};
/// The view back from stored_plot_view's bytes; nullopt when they are not such bytes (another
/// format version, another byte order, cut short, sizes that do not fit together).
std::optional<StoredPlotView> parse_stored_plot_view(const std::string& bytes);

}  // namespace brdfmap::service
