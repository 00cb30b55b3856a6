#include "daemon/jobs/fit_backend.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "daemon/http/problem.h"
#include "fit/fitter.h"
#include "image/image_io.h"
#include "math/conventions.h"
#include "math/errors.h"
#include "model/evaluate_directions.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"
#include "model/reconstruct_table.h"
#include "render/distribution_view.h"
#include "render/sphere_renderer.h"
#include "image/distribution_plot_data.h"
#include "image/plots.h"
#include "json/fit_json.h"
#include "json/table_io.h"
#include "json/viewer_model.h"
#include "table/table_interpolator.h"

namespace brdfmap::service {

const std::vector<std::string>& fit_option_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (const char* const* key = fit_option_keys(); key && *key; ++key) list.emplace_back(*key);
    return list;
  }();
  return names;
}

void validate_upload_format(const UploadFormat& format) {
  // Why parse_table_format: the names (and the bin/binary aliases) the CLI accepts too.
  if (format.format != "auto") parse_table_format(format.format);
  static const char* encodings[] = {"linear", "srgb", "utia_scaled"};
  if (std::find(std::begin(encodings), std::end(encodings), format.encoding) ==
      std::end(encodings)) {
    throw InvalidArgument("encoding '" + format.encoding +
                          "': expected one of linear, srgb, utia_scaled");
  }
}

BrdfTable parse_upload(const std::string& bytes, const UploadFormat& format) {
  validate_upload_format(format);
  ReadOptions options;
  if (format.format != "auto") options.format = parse_table_format(format.format);
  options.utia_encoding = parse_utia_encoding(format.encoding);
  return read_table(bytes, format.source_name, options);
}

FitOptions fit_options_from_query(const std::map<std::string, std::string>& query,
                                  int max_components) {
  const FitOptions options = fit_options_from_strings(query);
  // Why resolve: M and N of 0 mean "from the quality preset", which must respect the limit too.
  const FitOptions resolved = resolve_quality_preset(options);
  if (resolved.m_components > max_components || resolved.n_components > max_components) {
    throw InvalidArgument("fit options M and N must be at most " +
                          std::to_string(max_components) + " (--max-components), got M=" +
                          std::to_string(resolved.m_components) +
                          ", N=" + std::to_string(resolved.n_components));
  }
  return options;
}

BrdfTable parse_job_upload(const JobRecord& record, const std::string& bytes) {
  UploadFormat format;
  format.format = record.format;
  format.encoding = record.encoding;
  format.source_name = record.source_name;
  return parse_upload(bytes, format);
}

FitOutcome run_fit_job(const JobRecord& record, const BrdfTable& table,
                       const JobProgressSink& progress, int max_components) {
  const FitOptions options = fit_options_from_query(record.options, max_components);
  const ProgressCallback callback = [&progress](const FitProgress& p) {
    return progress(JobProgress{p.stage, p.outer_iteration, p.inner_iteration, p.objective,
                                p.fraction});
  };
  const FitResult result = fit_brdf(table, options, callback);
  FitOutcome outcome;
  outcome.fit_failed = result.diagnostics.status == FitStatus::failed;
  outcome.reason = result.diagnostics.reason;
  outcome.result_json = fit_result_to_json(result).dump(2) + "\n";
  return outcome;
}

std::shared_ptr<const FittedModel> load_fitted_model(const std::string& result_json) {
  const FitResult result = fit_result_from_json(nlohmann::json::parse(result_json));
  auto model = std::make_shared<FittedModel>();
  model->brdf = std::make_shared<FittedBrdf>(result.parameters);
  model->result_json = result_json;
  return model;
}

std::string reconstructed_table(const FittedModel& model, const std::string& format,
                                const GridRequest& grid) {
  const RegularGrid nodes =
      regular_grid(degrees_to_radians(grid.theta_step), degrees_to_radians(grid.theta_max),
                   degrees_to_radians(grid.phi_step));
  const BrdfTable table = reconstruct_table(*model.brdf, nodes);
  return write_table(table, parse_table_format(format));
}

TablePieces::TablePieces(std::shared_ptr<const FittedModel> model, const std::string& format,
                         const GridRequest& grid)
    : model_(std::move(model)),
      nodes_(regular_grid(degrees_to_radians(grid.theta_step), degrees_to_radians(grid.theta_max),
                          degrees_to_radians(grid.phi_step))) {
  const TableFormat table_format = parse_table_format(format);
  if (table_format != TableFormat::csv && table_format != TableFormat::json) {
    throw InvalidArgument("a table in pieces is csv or json, not " + format);
  }
  format_ = static_cast<int>(table_format);
  // The text around the samples, as the writers make it: that of the same table without samples.
  const std::string empty = write_table(reconstruct_table(*model_->brdf, RegularGrid{}), table_format);
  const std::string json_tail = "\n  ]\n}\n";
  if (table_format == TableFormat::json) {
    if (empty.size() < json_tail.size() || empty.compare(empty.size() - json_tail.size(), json_tail.size(), json_tail) != 0) {
      throw std::logic_error("the JSON table writer's text after the samples is not the expected one");
    }
    head_ = empty.substr(0, empty.size() - json_tail.size());
    tail_ = json_tail;
  } else {
    head_ = empty;
  }
  const std::size_t incidences = nodes_.theta_i.size() * nodes_.phi_i.size();
  const std::size_t per_incidence = std::max<std::size_t>(1, nodes_.theta_o.size() * nodes_.phi_o.size());
  incidences_per_piece_ = std::max<std::size_t>(1, kTableSamplesPerPiece / per_incidence);
  pieces_ = std::max<std::size_t>(1, (incidences + incidences_per_piece_ - 1) / incidences_per_piece_);
}

std::string TablePieces::piece(std::size_t index) const {
  const auto table_format = static_cast<TableFormat>(format_);
  const std::size_t incidences = nodes_.theta_i.size() * nodes_.phi_i.size();
  const std::size_t first = index * incidences_per_piece_;
  const std::size_t last = std::min(incidences, first + incidences_per_piece_);
  std::string out = index == 0 ? head_ : std::string();
  for (std::size_t k = first; k < last; ++k) {
    // The samples of one incidence in the whole grid's order (phi_o fastest, then theta_o): the
    // grid of this theta_i and phi_i alone, written as the whole table would be.
    RegularGrid one = nodes_;
    one.theta_i = {nodes_.theta_i[k / nodes_.phi_i.size()]};
    one.phi_i = {nodes_.phi_i[k % nodes_.phi_i.size()]};
    const std::string text = write_table(reconstruct_table(*model_->brdf, one), table_format);
    if (text.size() < head_.size() + tail_.size() || text.compare(0, head_.size(), head_) != 0) {
      throw std::logic_error("a table piece does not begin with the table's head");
    }
    // JSON rows after the first are separated by a comma (",\n    [...]").
    if (table_format == TableFormat::json && k != 0) out += ',';
    out.append(text, head_.size(), text.size() - head_.size() - tail_.size());
  }
  if (index + 1 == pieces_) out += tail_;
  return out;
}

std::vector<Rgb> evaluate_model(const FittedModel& model, const std::vector<std::array<double, 4>>& directions,
                                bool as_measured) {
  const MeasuredResponse& response = model.brdf->parameters().response;
  if (!as_measured || response.identity()) return evaluate_at_degrees(*model.brdf, directions);
  return evaluate_at_degrees(AsMeasuredBrdf(model.brdf, response), directions);
}

std::string viewer_model(const FittedModel& model) {
  return viewer_model_json(*model.brdf).dump();
}

std::string render_preview(const FittedModel& model, const BrdfTable* measured,
                           const PreviewRequest& request) {
  RenderOptions options;
  options.size = request.size;
  options.tangent_angle = degrees_to_radians(request.tangent_degrees);
  options.threads = std::max(1, request.threads);
  std::unique_ptr<TableInterpolator> interpolator;
  if (request.source != "fitted") {
    if (!measured || !measured->grid) {
      throw ApiError(409, "not-gridded",
                     "source=" + request.source +
                         " needs an upload on a regular grid (UTIA-like); this one is scattered "
                         "or MERL's half/difference layout; use source=fitted");
    }
    InterpolatorOptions interpolation;
    interpolation.corners = request.measured_interp;
    interpolation.incidence = request.incidence_interp;
    interpolator = std::make_unique<TableInterpolator>(*measured, interpolation);
  }
  PngOptions png;
  png.exposure_ev = request.exposure;
  std::vector<unsigned char> bytes;
  if (request.source == "compare") {
    if (request.exr) {
      throw ApiError(400, "invalid-parameter", "source=compare is a PNG sheet; use preview.png");
    }
    ComparisonRow row;
    row.label = "measured | fitted | difference";
    row.measured = render_sphere(*interpolator, request.lights, options);
    row.reconstructed = render_sphere(*model.brdf, request.lights, options);
    bytes = comparison_sheet_png({row}, png);
  } else {
    const BrdfFunction& brdf =
        request.source == "measured" ? static_cast<const BrdfFunction&>(*interpolator) : *model.brdf;
    if (request.exr) {
      bytes = encode_exr(render_sphere(brdf, request.lights, options));
    } else {
      // The PNG encoded while the render goes on, band by band: a lone client gets its preview
      // about when the render ends, and with every render slot busy it costs no more CPU than
      // after it (the bytes are the same). Why one encoder thread: it deflates a band in a
      // fraction of the time the one-thread render takes to shade it, so more would only wait.
      bytes = render_sphere_png(brdf, request.lights, options, png, 1).png;
    }
  }
  return std::string(bytes.begin(), bytes.end());
}

std::string render_plot(const FittedModel& model, const BrdfTable& measured,
                        const std::string& kind, int size) {
  return render_plot(*plot_view(model, measured), kind, size);
}

std::shared_ptr<const DistributionView> plot_view(const FittedModel& model, const BrdfTable& measured) {
  return std::make_shared<const DistributionView>(distribution_view(*model.brdf, &measured));
}

std::string render_plot(const DistributionView& view, const std::string& kind, int size) {
  DistributionPlotData data = distribution_plot_data(view, "");
  PlotStyle style;
  style.panel_width = size;
  // Why 64: the smallest panel the plot layer accepts.
  style.panel_height = std::max(64, size * 2 / 3);
  std::vector<unsigned char> bytes;
  if (kind == "distribution") {
    data.title = "observed d | fitted f";
    bytes = plot_distribution_png(data, style);
  } else {
    const auto panels = distribution_slices(
        data, {0.0, degrees_to_radians(90.0)}, {degrees_to_radians(10.0), degrees_to_radians(30.0)});
    bytes = plot_lines_png(panels, style);
  }
  return std::string(bytes.begin(), bytes.end());
}

namespace {

constexpr char kPlotViewMagic[] = "brdfmap-plot-view/1\n";
constexpr std::uint32_t kByteOrderMark = 0x01020304u;

template <class T>
void append_raw(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

template <class T>
void append_array(std::string& out, const std::vector<T>& values) {
  append_raw(out, static_cast<std::uint64_t>(values.size()));
  if (!values.empty()) out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

/// Reads what append_raw / append_array wrote; false when the bytes end first.
class RawReader {
 public:
  explicit RawReader(const std::string& bytes, std::size_t offset) : bytes_(bytes), at_(offset) {}
  template <class T>
  bool read(T& value) {
    if (bytes_.size() - at_ < sizeof value) return false;
    std::memcpy(&value, bytes_.data() + at_, sizeof value);
    at_ += sizeof value;
    return true;
  }
  template <class T>
  bool read_array(std::vector<T>& values, std::uint64_t max_count) {
    std::uint64_t count = 0;
    if (!read(count) || count > max_count || (bytes_.size() - at_) / sizeof(T) < count) return false;
    values.resize(static_cast<std::size_t>(count));
    if (count != 0) std::memcpy(values.data(), bytes_.data() + at_, values.size() * sizeof(T));
    at_ += values.size() * sizeof(T);
    return true;
  }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  std::size_t at_;
};

}  // namespace

std::string stored_plot_view(const DistributionView& view, bool gridded) {
  std::string out(kPlotViewMagic);
  append_raw(out, kByteOrderMark);
  append_raw(out, static_cast<std::int32_t>(view.lobe));
  append_raw(out, static_cast<std::uint8_t>(gridded ? 1 : 0));
  append_array(out, view.theta_h);
  append_array(out, view.phi_h);
  append_array(out, view.fitted);
  append_array(out, view.observed);
  append_array(out, view.observed_mask);
  std::vector<std::uint64_t> counts(view.sample_counts.begin(), view.sample_counts.end());
  append_array(out, counts);
  return out;
}

std::optional<StoredPlotView> parse_stored_plot_view(const std::string& bytes) {
  const std::size_t magic = sizeof kPlotViewMagic - 1;
  if (bytes.compare(0, magic, kPlotViewMagic) != 0) return std::nullopt;
  RawReader in(bytes, magic);
  std::uint32_t order = 0;
  std::int32_t lobe = 0;
  std::uint8_t gridded = 0;
  if (!in.read(order) || order != kByteOrderMark || !in.read(lobe) || !in.read(gridded)) return std::nullopt;
  // The bounds of DistributionViewOptions (render/distribution_view.h).
  constexpr std::uint64_t kMaxTheta = 1000, kMaxPhi = 4000, kMaxCells = kMaxTheta * kMaxPhi;
  auto view = std::make_shared<DistributionView>();
  std::vector<std::uint64_t> counts;
  if (!in.read_array(view->theta_h, kMaxTheta) || !in.read_array(view->phi_h, kMaxPhi) ||
      !in.read_array(view->fitted, kMaxCells) || !in.read_array(view->observed, kMaxCells) ||
      !in.read_array(view->observed_mask, kMaxCells) || !in.read_array(counts, kMaxCells) || !in.at_end()) {
    return std::nullopt;
  }
  const std::size_t cells = view->theta_h.size() * view->phi_h.size();
  if (cells == 0 || view->fitted.size() != cells || view->observed.size() != cells ||
      view->observed_mask.size() != cells || counts.size() != cells || (lobe != 0 && lobe != 1)) {
    return std::nullopt;
  }
  view->sample_counts.assign(counts.begin(), counts.end());
  view->lobe = lobe;
  return StoredPlotView{std::move(view), gridded != 0};
}

}  // namespace brdfmap::service
