// The handlers of Service for results of finished fits: reconstructed tables, evaluation,
// previews and plots, with the in-memory model, table and render caches.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "daemon/service.h"

#include "daemon/http/head_limits.h"
#include "daemon/http/http_params.h"
#include "daemon/http/problem.h"
#include "formats/direction_csv.h"
#include "json/front_end_defaults.h"
#include "json/light_spec.h"
#include "math/errors.h"

namespace brdfmap::service {
namespace {

using nlohmann::json;

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string canonical_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

/// The rows of a JSON directions body as far as its brackets tell: its '[' outside strings,
/// less the list's own (in a body the reader accepts, every other '[' opens a row).
std::size_t json_row_count(const std::string& body) {
  std::size_t opens = 0;
  bool in_string = false, escaped = false;
  for (const char c : body) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[') {
      ++opens;
    }
  }
  return opens == 0 ? 0 : opens - 1;
}

/// The direction rows of a CSV body at least: its lines with something before a '#' other than
/// blanks, less the header. The reader (formats/direction_csv.h) skips blank lines and comments
/// and reads every other line as the header or a row, so it reads at least this many rows.
std::size_t csv_row_count(const std::string& body) {
  std::size_t lines = 0;
  bool content = false, comment = false;
  for (const char c : body) {
    if (c == '\n') {
      lines += content ? 1 : 0;
      content = comment = false;
    } else if (c == '#') {
      comment = true;
    } else if (!comment && static_cast<unsigned char>(c) > ' ') {
      content = true;
    }
  }
  lines += content ? 1 : 0;
  return lines == 0 ? 0 : lines - 1;
}

/// 413 before anything is parsed when the body has more rows than `max_rows`: parsed, the
/// rows past the limit had cost up to 1.5 times the 32 MB of a million rows on top of the body
/// (4.5 million JSON rows in 42 MiB: VmRSS +75 MiB before their 413).
void check_row_count(std::size_t rows, std::size_t max_rows) {
  if (rows > max_rows) {
    throw ApiError(413, "too-many-rows",
                   "at most " + std::to_string(max_rows) + " directions per request; the body has " +
                       std::to_string(rows));
  }
}

/// Reads evaluate's CSV body (formats/direction_csv.h) as 400 / 413 problems.
std::vector<DegreeDirections> parse_direction_csv_body(const std::string& body,
                                                       std::size_t max_rows) {
  check_row_count(csv_row_count(body), max_rows);
  try {
    return parse_direction_csv(body, "directions", max_rows);
  } catch (const TooManyDirections& e) {
    throw ApiError(413, "too-many-rows", e.what());
  } catch (const FormatError& e) {
    throw ApiError(400, "bad-directions", e.what());
  }
}

/// The streaming (SAX) reader of evaluate's JSON body {"directions": [[theta_i, phi_i, theta_o,
/// phi_o], ...]}: rows go straight into the result, so memory is the directions themselves, and
/// the request is refused at the event that shows it is wrong: 413 at the first row past
/// `max_rows`, 400 at the first misplaced value, never after a document tree of the whole body.
class DirectionSax : public json::json_sax_t {
 public:
  explicit DirectionSax(std::size_t max_rows) : max_rows_(max_rows) {}
  std::vector<std::array<double, 4>> directions;

  bool null() override { return value(false, 0.0); }
  bool boolean(bool) override { return value(false, 0.0); }
  bool number_integer(number_integer_t v) override { return value(true, static_cast<double>(v)); }
  bool number_unsigned(number_unsigned_t v) override { return value(true, static_cast<double>(v)); }
  bool number_float(number_float_t v, const string_t&) override { return value(true, v); }
  bool string(string_t&) override { return value(false, 0.0); }
  bool binary(binary_t&) override { return value(false, 0.0); }
  bool start_object(std::size_t) override {
    if (depth_ != 0) return value(false, 0.0);
    depth_ = 1;
    return true;
  }
  bool end_object() override {
    if (!seen_) throw shape();
    depth_ = 0;
    return true;
  }
  bool key(string_t& k) override {
    if (k != "directions") throw ApiError(400, "bad-directions", "directions: unknown field '" + k + "'");
    if (seen_) throw ApiError(400, "bad-directions", "directions: the field 'directions' appears twice");
    seen_ = true;
    return true;
  }
  bool start_array(std::size_t) override {
    if (depth_ == 1) {
      depth_ = 2;
      return true;
    }
    if (depth_ == 2) {
      if (directions.size() >= max_rows_) {
        throw ApiError(413, "too-many-rows",
                       "at most " + std::to_string(max_rows_) + " directions per request");
      }
      depth_ = 3;
      elements_ = 0;
      return true;
    }
    return value(false, 0.0);
  }
  bool end_array() override {
    if (depth_ == 3) {
      if (elements_ != 4) throw row_error();
      const auto& d = row_;
      if (d[0] < 0 || d[0] > 90 || d[2] < 0 || d[2] > 90) {
        throw ApiError(400, "bad-directions", "directions[" + std::to_string(directions.size()) +
                                                  "]: theta_i and theta_o must lie in [0, 90] degrees");
      }
      directions.push_back(row_);
      depth_ = 2;
      return true;
    }
    depth_ = 1;
    return true;
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& e) override {
    // Why two cases: a number beyond the double range (1e999) is out_of_range, not parse_error.
    if (e.id == 406) throw ApiError(400, "bad-json", std::string("directions: invalid JSON: ") + e.what());
    throw ApiError(400, "bad-json", "directions: invalid JSON at byte " + std::to_string(position) +
                                        ": expected a JSON object");
  }

 private:
  ApiError shape() const {
    return ApiError(400, "bad-directions",
                    "directions: expected {\"directions\": [[theta_i, phi_i, theta_o, phi_o], ...]}");
  }
  ApiError row_error() const {
    return ApiError(400, "bad-directions", "directions[" + std::to_string(directions.size()) +
                                               "]: expected an array of 4 numbers");
  }
  /// A scalar (or a nested value): only numbers inside a row are in place.
  bool value(bool is_number, double v) {
    if (depth_ != 3) {
      if (depth_ == 2) throw row_error();
      throw shape();
    }
    if (elements_ >= 4) throw row_error();
    if (!is_number || !std::isfinite(v)) {
      throw ApiError(400, "bad-directions", "directions[" + std::to_string(directions.size()) +
                                                "][" + std::to_string(elements_) +
                                                "]: expected a number");
    }
    row_[elements_++] = v;
    return true;
  }

  std::size_t max_rows_;
  int depth_ = 0;  ///< 0 outside, 1 the object, 2 the directions array, 3 a row
  bool seen_ = false;
  std::size_t elements_ = 0;
  std::array<double, 4> row_{};
};

std::vector<std::array<double, 4>> parse_direction_json(const std::string& body,
                                                        std::size_t max_rows) {
  check_row_count(json_row_count(body), max_rows);
  DirectionSax reader(max_rows);
  if (!json::sax_parse(body.begin(), body.end(), &reader)) {
    throw ApiError(400, "bad-json", "directions: invalid JSON");
  }
  return std::move(reader.directions);
}

/// Light #index of the query (json/light_spec.h), 400 naming it when malformed.
DirectionalLight parse_light(const std::string& text, std::size_t index) {
  try {
    return parse_light_spec(text, kDefaultLightSolidAngle);
  } catch (const InvalidArgument& e) {
    throw ApiError(400, "invalid-parameter",
                   "light #" + std::to_string(index + 1) + ": " + e.what());
  }
}

}  // namespace

std::shared_ptr<const FittedModel> Service::fitted_model(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(models_mutex_);
    if (const auto it = models_.find(id); it != models_.end()) return it->second;
  }
  const auto job = jobs_->get(id);
  if (!job) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
  if (job->record.status != JobStatus::succeeded) {
    throw ApiError(409, "fit-not-ready",
                   "fit " + id + " is " + to_string(job->record.status) +
                       "; results exist only for succeeded fits");
  }
  const auto text = jobs_->result_json(id);
  if (!text) {
    // Deleted since the status check (result_json waits for a DELETE in progress).
    if (!jobs_->get(id)) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
    throw std::runtime_error("fit " + id + ": result.json is missing");
  }
  auto model = load_fitted_model(*text);
  std::lock_guard<std::mutex> lock(models_mutex_);
  // Why bounded: each model holds shadowing tables; keep the recently used ones only.
  if (models_.size() >= 32) models_.erase(models_.begin());
  models_[id] = model;
  return model;
}

std::shared_ptr<WorkSlots::Lease> Service::send_slot(std::size_t bytes) {
  // Why one slot for the largest bodies: two 35 MB MERL tables held by clients that do not
  // read already pass the 64 MB bound on memory per hostile case.
  WorkSlots& slots = bytes >= kHugeBodyBytes ? huge_send_slots_ : send_slots_;
  std::optional<WorkSlots::Lease> slot = slots.acquire(std::chrono::seconds(config_.render_wait_s));
  if (!slot) {
    throw ApiError(503, "busy",
                   "every slot for large responses (" + std::to_string(slots.capacity()) + ")" +
                       busy_wait_text(config_.render_wait_s) + "; retry later",
                   {{"Retry-After", "2"}});
  }
  // Why: a client that left while this waited (one that never read) would only make the
  // service build a large body nobody receives.
  if (head_limits_client_gone()) {
    throw ApiError(503, "client-gone", "the client closed its connection while the response waited");
  }
  return std::make_shared<WorkSlots::Lease>(std::move(*slot));
}

std::string Service::entity_tag(const std::string& bytes) { return "\"" + fnv1a_hex(bytes) + "\""; }

void Service::send_body(const httplib::Request& req, httplib::Response& res,
                        std::shared_ptr<const std::string> bytes, const std::string& content_type,
                        const std::string& etag, std::shared_ptr<WorkSlots::Lease> lease) {
  if (!etag.empty()) {
    res.set_header("ETag", etag);
    // As sent: a "%22" that httplib decodes to a quote is not the tag.
    if (header_as_sent(req, "If-None-Match") == etag) {
      res.status = 304;
      return;
    }
  }
  res.status = 200;
  // Why a content provider over the shared bytes: set_content copies the body into every
  // response, so clients that do not read held one copy each (20 of a MERL export: 700 MB).
  // Here a connection holds a reference and writes it in 64 KiB pieces; a large body also
  // holds one of a few send slots until it is sent, so bodies not cached and not shared are
  // bounded in number, not only in time (the write timeout).
  if (!lease && bytes->size() >= kLargeBodyBytes) lease = send_slot(bytes->size());
  const std::size_t size = bytes->size();
  // Pipelined requests behind this one: end the connection after the body (see
  // close_after_response in service.cpp: httplib closes when a provider reports failure).
  const bool close = head_limits_pipelined();
  if (close) res.set_header("Connection", "close");
  // One owner for both, the bytes destroyed before the slot is given back: the slot's release
  // hands the freed heap back to the system (release_freed_heap).
  struct Sending {
    std::shared_ptr<WorkSlots::Lease> lease;
    std::shared_ptr<const std::string> bytes;
    ~Sending() { bytes.reset(); }
  };
  auto sending = std::make_shared<Sending>(Sending{std::move(lease), std::move(bytes)});
  res.set_content_provider(
      size, content_type,
      [sending, close, size](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        const std::size_t piece = std::min<std::size_t>(length, 64 * 1024);
        const bool written = sink.write(sending->bytes->data() + offset, piece);
        return written && !(close && offset + piece >= size);
      });
}

void Service::stream_pieces(const httplib::Request& req, httplib::Response& res,
                            const std::string& content_type, std::size_t count,
                            std::function<std::string(std::size_t)> piece) {
  (void)req;
  res.status = 200;
  // Pipelined requests behind this one: end the connection after the body (see send_body).
  const bool close = head_limits_pipelined();
  if (close) res.set_header("Connection", "close");
  struct Progress {
    std::size_t next = 0;
  };
  auto progress = std::make_shared<Progress>();
  auto make = std::make_shared<std::function<std::string(std::size_t)>>(std::move(piece));
  res.set_chunked_content_provider(
      content_type, [this, progress, make, count, close](std::size_t, httplib::DataSink& sink) {
        if (progress->next >= count) {
          sink.done();
          return !close;
        }
        const std::size_t index = progress->next++;
        try {
          const auto text = render_off_thread([make, index] {
            return std::make_shared<const std::string>((*make)(index));
          });
          // An empty write would end httplib's loop; a piece with no text is skipped.
          return text->empty() || sink.write(text->data(), text->size());
        } catch (const std::exception& e) {
          // The status line is sent: the connection ends without the last chunk, which tells
          // the client the answer is incomplete.
          logger_->warn("streamed answer cut at piece {} of {}: {}", index, count, e.what());
          return false;
        }
      });
}

std::shared_ptr<const BrdfTable> Service::measured_table(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(models_mutex_);
    if (const auto it = tables_.find(id); it != tables_.end()) return it->second;
  }
  const auto job = jobs_->get(id);
  if (!job) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
  // Why one at a time: a large upload (a MERL file: 35 MB read, 93 MB of samples) parsed in
  // every render slot at once held that much per slot.
  const bool large_upload = job->record.upload_bytes >= kHugeBodyBytes;
  const std::optional<WorkSlots::Lease> large =
      large_upload ? huge_parse_slots_.acquire(std::chrono::seconds(config_.render_wait_s))
                   : std::optional<WorkSlots::Lease>();
  if (large_upload) {
    if (!large) {
      throw ApiError(503, "busy",
                     "the slot for parsing large uploads" + busy_wait_text(config_.render_wait_s) +
                         "; retry later",
                     {{"Retry-After", "2"}});
    }
    std::lock_guard<std::mutex> lock(models_mutex_);
    if (const auto it = tables_.find(id); it != tables_.end()) return it->second;
  }
  auto table = std::make_shared<const BrdfTable>(parse_job_upload(job->record, jobs_->upload(id)));
  remember_measured_table(id, table);
  return table;
}

std::shared_ptr<const DistributionView> Service::remembered_plot_view(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(models_mutex_);
    const auto it = views_.find(id);
    if (it != views_.end()) return it->second;
  }
  // Not in memory (a restart since the fit, or evicted): the view stored with the fit's results.
  std::optional<std::string> bytes;
  try {
    bytes = jobs_->plot_view(id);
  } catch (const std::exception& e) {
    logger_->warn("fit {}: cannot read its plot view: {}", id, e.what());
  }
  if (!bytes) return nullptr;
  std::optional<StoredPlotView> stored = parse_stored_plot_view(*bytes);
  bytes.reset();
  if (!stored) {
    logger_->warn("fit {}: its stored plot view is not readable; its plots parse the upload", id);
    return nullptr;
  }
  if (!stored->gridded) {
    std::lock_guard<std::mutex> lock(models_mutex_);
    ungridded_.insert(id);
  }
  remember_plot_view(id, stored->view);
  return stored->view;
}

void Service::remember_plot_view(const std::string& id, std::shared_ptr<const DistributionView> view) {
  std::lock_guard<std::mutex> lock(models_mutex_);
  views_.erase(id);
  if (views_.size() >= kPlotViews) views_.erase(views_.begin());
  views_[id] = std::move(view);
}

void Service::remember_measured_table(const std::string& id,
                                      std::shared_ptr<const BrdfTable> table) {
  std::lock_guard<std::mutex> lock(models_mutex_);
  if (!table->grid) ungridded_.insert(id);
  // Why a byte bound and not only a count: a MERL table is about 90 MB in memory, so four of
  // them held 360 MB after the plots that needed them. A table above the budget is parsed
  // again (inside a render slot) when asked for; its plots are cached in the render cache.
  const auto bytes_of = [](const BrdfTable& t) { return t.samples.size() * sizeof(BrdfSample); };
  if (bytes_of(*table) > kMeasuredTableBudget) return;
  tables_.erase(id);
  std::size_t held = bytes_of(*table);
  for (const auto& [key, kept] : tables_) held += bytes_of(*kept);
  while (!tables_.empty() && (tables_.size() >= 4 || held > kMeasuredTableBudget)) {
    held -= bytes_of(*tables_.begin()->second);
    tables_.erase(tables_.begin());
  }
  tables_[id] = std::move(table);
}

void Service::forget_job(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(models_mutex_);
    models_.erase(id);
    tables_.erase(id);
    views_.erase(id);
    ungridded_.erase(id);
  }
  render_cache_.erase_prefix(id + "|");
}

WorkSlots::Lease Service::render_slot() {
  // Why ask whether the client is still there while waiting: a render for a client that left
  // would hold this connection thread for --render-wait and then a slot, for nobody.
  std::optional<WorkSlots::Lease> slot =
      render_slots_.acquire(std::chrono::seconds(config_.render_wait_s),
                            [] { return head_limits_client_gone(); }, std::chrono::milliseconds(100));
  if (!slot && head_limits_client_gone()) {
    throw ApiError(503, "client-gone", "the client closed its connection while the render waited for a slot");
  }
  if (!slot) {
    throw ApiError(503, "busy",
                   "every render slot (" + std::to_string(render_slots_.capacity()) + ", --render-slots)" +
                       busy_wait_text(config_.render_wait_s) + "; retry later",
                   {{"Retry-After", "2"}});
  }
  return std::move(*slot);
}

bool Service::outcome_is_shared(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const ApiError& e) {
    return e.type_slug() != "client-gone";
  } catch (...) {
    return true;
  }
}

ApiError Service::render_abandoned(const RenderAbandoned& e) {
  if (head_limits_client_gone()) {
    return ApiError(503, "client-gone", std::string(e.what()) + "; nothing is delivered");
  }
  return ApiError(503, "stopping", std::string(e.what()) + "; retry shortly", {{"Retry-After", "5"}});
}

void Service::handle_table(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {"format", "theta_step", "phi_step", "theta_max"});
  const std::string id = path_fit_id(req);
  const std::string format = query_choice(req, "format", "csv", {"csv", "json", "utia"});
  GridRequest grid;
  if (format == "utia") {
    // The UTIA layout is fixed; other steps cannot be written as a .bin file.
    grid = GridRequest{kUtiaThetaStepDeg, kUtiaPhiStepDeg, kUtiaThetaMaxDeg};
    if (query_number(req, "theta_step", kUtiaThetaStepDeg, 0.5, 90) != kUtiaThetaStepDeg ||
        query_number(req, "phi_step", kUtiaPhiStepDeg, 0.5, 360) != kUtiaPhiStepDeg ||
        query_number(req, "theta_max", kUtiaThetaMaxDeg, 0, 90) != kUtiaThetaMaxDeg) {
      throw ApiError(400, "invalid-parameter",
                     "format=utia has the fixed grid theta_step=15, phi_step=7.5, theta_max=75");
    }
  } else {
    grid.theta_step = query_number(req, "theta_step", kDefaultTableThetaStepDeg, 0.5, 90);
    grid.phi_step = query_number(req, "phi_step", kDefaultTablePhiStepDeg, 0.5, 360);
    grid.theta_max = query_number(req, "theta_max", kDefaultTableThetaMaxDeg, 0, 90);
  }
  const double thetas = std::floor(grid.theta_max / grid.theta_step + 1e-9) + 1;
  const double phis = std::ceil(360.0 / grid.phi_step - 1e-9);
  // Why: a tiny step would ask for billions of samples; 2 million is 8x the UTIA grid.
  if (thetas * thetas * phis * phis > 2e6) {
    throw ApiError(400, "invalid-parameter",
                   "the grid would have " + format_number(thetas * thetas * phis * phis) +
                       " samples; at most 2000000 (increase theta_step or phi_step)");
  }
  const auto model = fitted_model(id);
  const std::string key = id + "|table|" + format + "|" + canonical_number(grid.theta_step) + "|" +
                          canonical_number(grid.phi_step) + "|" + canonical_number(grid.theta_max);
  // About 30 bytes a sample as CSV, 100 as JSON.
  const std::size_t estimate = static_cast<std::size_t>(thetas * thetas * phis * phis * 30);
  const std::string type = format == "csv"    ? "text/csv"
                           : format == "json" ? "application/json"
                                              : "application/octet-stream";
  if (format != "utia" && estimate >= kLargeBodyBytes) {
    // Streamed in pieces made as the client reads (TablePieces): held whole, such a table
    // (up to 200 MB of JSON at the sample cap, and its samples beside it while written) cost
    // each connection that much; 8 clients that did not read one: VmRSS +499 MiB. Its bytes
    // depend only on the fit and the grid, so its ETag is made from them.
    const std::string etag = entity_tag(key + "\n" + model->result_json);
    res.set_header("ETag", etag);
    if (header_as_sent(req, "If-None-Match") == etag) {
      res.status = 304;
      return;
    }
    auto pieces = std::make_shared<const TablePieces>(model, format, grid);
    stream_pieces(req, res, type, pieces->pieces(), [pieces](std::size_t i) { return pieces->piece(i); });
    return;
  }
  std::string etag;
  std::shared_ptr<const std::string> bytes = render_cache_.get(key, &etag);
  std::shared_ptr<WorkSlots::Lease> sending;
  if (!bytes) {
    // A large table is held while it is sent: take its send slot before making it, so that
    // clients that do not read cannot each hold one (larger CSV and JSON tables are streamed).
    if (estimate >= kLargeBodyBytes) sending = send_slot(estimate);
    const auto made = cached_render(key, [model, format, grid] {
      return std::make_shared<const std::string>(reconstructed_table(*model, format, grid));
    });
    bytes = made.bytes;
    etag = made.etag;
  }
  if (format == "utia") {
    res.set_header("Content-Disposition", "attachment; filename=\"" + id + ".bin\"");
  }
  send_body(req, res, std::move(bytes), type, etag, std::move(sending));
}

void Service::handle_evaluate(const httplib::Request& req, httplib::Response& res,
                              const std::string& body) {
  check_query(req, {"read"});
  const std::string id = path_fit_id(req);
  // read=material (the default): the fitted material; read=measured: what the instrument reads
  // of it (the fit's measured response applied, as `brdfmap eval --as-measured`).
  const bool as_measured = query_choice(req, "read", "material", {"material", "measured"}) == "measured";
  const std::string type = media_type(req);
  if (type != "text/csv" && type != "application/json") {
    throw ApiError(415, "unsupported-media-type",
                   "evaluate expects text/csv or application/json, got '" + type + "'");
  }
  const std::size_t max_rows = 1000000;
  const auto model = fitted_model(id);
  const bool csv = type == "text/csv";
  const std::size_t rows = csv ? csv_row_count(body) : json_row_count(body);
  check_row_count(rows, max_rows);
  // A large answer (about 25 bytes a row as CSV, 60 as JSON, a million rows allowed) holds a
  // send slot from before its directions are parsed until it is sent: the directions (32 bytes
  // a row) are held while it streams, and clients that do not read could otherwise hold them
  // each (before: the whole answer, set_content's copy and a JSON document tree of the values;
  // 8 clients that did not read 200,000 rows: VmRSS +541 MiB).
  std::shared_ptr<WorkSlots::Lease> sending;
  if (rows * 64 >= kLargeBodyBytes) sending = send_slot(rows * 64);
  auto directions = std::make_shared<const std::vector<DegreeDirections>>(
      csv ? parse_direction_csv_body(body, max_rows) : parse_direction_json(body, max_rows));
  // Evaluated and written in pieces of kRowsPerPiece rows on the render threads (a million rows
  // are seconds of CPU), each piece's text as the whole answer's would be: the CSV writer's
  // rows after its header line, the JSON values row by row (never a document tree of them).
  constexpr std::size_t kRowsPerPiece = 16384;
  const std::size_t count = std::max<std::size_t>(1, (directions->size() + kRowsPerPiece - 1) / kRowsPerPiece);
  auto piece = [model, directions, as_measured, csv, count, sending](std::size_t index) {
    const std::size_t begin = std::min(directions->size(), index * kRowsPerPiece);
    const std::size_t end = std::min(directions->size(), begin + kRowsPerPiece);
    const std::vector<DegreeDirections> part(directions->begin() + static_cast<std::ptrdiff_t>(begin),
                                             directions->begin() + static_cast<std::ptrdiff_t>(end));
    const auto values = evaluate_model(*model, part, as_measured);
    std::string out;
    if (csv) {
      out = write_direction_values_csv(part, values);
      if (index != 0) out.erase(0, out.find('\n') + 1);  // the header line once
      return out;
    }
    out = index == 0 ? "{\"values\":[" : "";
    out.reserve(out.size() + values.size() * 60 + 2);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (begin + i != 0) out += ',';
      out += json::array({values[i][0], values[i][1], values[i][2]}).dump();
    }
    if (index + 1 == count) out += "]}";
    return out;
  };
  stream_pieces(req, res, csv ? "text/csv" : "application/json", count, std::move(piece));
}

void Service::handle_preview(const httplib::Request& req, httplib::Response& res, bool exr) {
  if (exr) {
    check_query(req, {"light", "size", "tangent", "source", "measured_interp", "incidence_interp"}, {"light"});
  } else {
    check_query(req, {"light", "size", "tangent", "source", "measured_interp", "incidence_interp", "exposure"},
                {"light"});
  }
  const std::string id = path_fit_id(req);
  PreviewRequest preview;
  preview.exr = exr;
  const std::vector<std::string> light_texts = query_values(req, "light");
  const std::size_t light_count = light_texts.size();
  if (light_count > static_cast<std::size_t>(config_.max_lights)) {
    throw ApiError(400, "invalid-parameter",
                   "at most " + std::to_string(config_.max_lights) + " lights (--max-lights), got " +
                       std::to_string(light_count));
  }
  std::string key = id + "|preview|" + (exr ? "exr" : "png");
  for (std::size_t i = 0; i < light_count; ++i) {
    preview.lights.push_back(parse_light(light_texts[i], i));
  }
  if (preview.lights.empty()) preview.lights.push_back(parse_light_spec("0,0", kDefaultLightSolidAngle));
  for (const auto& light : preview.lights) {
    key += "|" + canonical_number(light.direction.x) + "," + canonical_number(light.direction.y) +
           "," + canonical_number(light.direction.z) + "," + canonical_number(light.radiance[0]) +
           "," + canonical_number(light.radiance[1]) + "," + canonical_number(light.radiance[2]) +
           "," + canonical_number(light.solid_angle);
  }
  preview.size = query_integer(req, "size", std::min(256, config_.max_preview_px), 8,
                               config_.max_preview_px);
  preview.tangent_degrees = query_number(req, "tangent", 0.0, -360.0, 360.0);
  preview.source = query_choice(req, "source", "fitted", {"measured", "fitted", "compare"});
  const std::string interp =
      query_choice(req, "measured_interp", "strict", {"strict", "renormalize", "nearest"});
  if (req.has_param("measured_interp") && preview.source == "fitted") {
    throw ApiError(400, "invalid-parameter",
                   "measured_interp applies to source=measured or source=compare (the measured "
                   "table's interpolation), not to source=fitted");
  }
  preview.measured_interp = parse_corner_rule(interp);
  const std::string incidence = query_choice(req, "incidence_interp", "linear", {"linear", "mirror"});
  if (req.has_param("incidence_interp") && preview.source == "fitted") {
    throw ApiError(400, "invalid-parameter",
                   "incidence_interp applies to source=measured or source=compare (the measured "
                   "table's interpolation between its incidences), not to source=fitted");
  }
  preview.incidence_interp = parse_incidence_rule(incidence);
  preview.exposure = exr ? 0.0 : query_number(req, "exposure", 0.0, -64.0, 64.0);
  key += "|" + std::to_string(preview.size) + "|" + canonical_number(preview.tangent_degrees) +
         "|" + preview.source + "|" + interp + "|" + incidence + "|" + canonical_number(preview.exposure);

  const auto model = fitted_model(id);
  std::string etag;
  std::shared_ptr<const std::string> bytes = render_cache_.get(key, &etag);
  if (!bytes && preview.source != "fitted") {
    // A large table's stored plot view says whether it is gridded (after a restart, before
    // anything parsed the upload): it is loaded here if it is not in memory yet.
    (void)remembered_plot_view(id);
    std::lock_guard<std::mutex> lock(models_mutex_);
    if (ungridded_.count(id) != 0) {
      // Known from an earlier parse: answered without parsing the upload again.
      throw ApiError(409, "not-gridded",
                     "source=" + preview.source +
                         " needs an upload on a regular grid (UTIA-like); this one is scattered "
                         "or MERL's half/difference layout; use source=fitted");
    }
  }
  if (!bytes) {
    // The slot first: parsing the stored upload (80 MB for a MERL table) is work that costs
    // memory per request too; both run on the render threads.
    const auto made = cached_render(key, [this, model, id, preview] {
      std::shared_ptr<const BrdfTable> measured;
      if (preview.source != "fitted") measured = measured_table(id);
      // A lone preview on an idle service (no other render, upload parse or fit running: its
      // own slot is the one in use) renders on every core; otherwise on its slot's thread alone.
      PreviewRequest request = preview;
      const bool alone = render_slots_.in_use() <= 1 && upload_lane_.in_use() == 0 && jobs_->running_count() == 0;
      request.threads = alone ? std::max(1, static_cast<int>(std::thread::hardware_concurrency())) : 1;
      return std::make_shared<const std::string>(render_preview(*model, measured.get(), request));
    });
    bytes = made.bytes;
    etag = made.etag;
  }
  send_body(req, res, std::move(bytes), exr ? "image/x-exr" : "image/png", etag);
}

void Service::handle_plot(const httplib::Request& req, httplib::Response& res,
                          const std::string& kind) {
  check_query(req, {"size"});
  const std::string id = path_fit_id(req);
  const int size = query_integer(req, "size", std::min(512, config_.max_preview_px), 64,
                                 config_.max_preview_px);
  const auto model = fitted_model(id);
  const std::string key = id + "|plot|" + kind + "|" + std::to_string(size);
  std::string etag;
  std::shared_ptr<const std::string> bytes = render_cache_.get(key, &etag);
  if (!bytes) {
    // The upload is parsed inside the slot too (see handle_preview).
    const auto made = cached_render(key, [this, model, id, kind, size] {
      std::shared_ptr<const DistributionView> view = remembered_plot_view(id);
      if (!view) {
        std::shared_ptr<const BrdfTable> measured = measured_table(id);
        view = plot_view(*model, *measured);
        if (measured->samples.size() * sizeof(BrdfSample) >= kPlotViewTableBytes) {
          remember_plot_view(id, view);
          // Stored too (a fit that ended without one: before plot views were stored, or one
          // that could not be written then), so that no later daemon parses the upload again.
          try {
            jobs_->save_plot_view(id, stored_plot_view(*view, static_cast<bool>(measured->grid)));
          } catch (const std::exception& e) {
            logger_->warn("fit {}: cannot store its plot view: {}", id, e.what());
          }
        }
      }
      return std::make_shared<const std::string>(render_plot(*view, kind, size));
    });
    bytes = made.bytes;
    etag = made.etag;
  }
  send_body(req, res, std::move(bytes), "image/png", etag);
}

void Service::handle_model(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  const std::string id = path_fit_id(req);
  const auto model = fitted_model(id);
  const std::string key = id + "|model";
  std::string etag;
  std::shared_ptr<const std::string> bytes = render_cache_.get(key, &etag);
  if (!bytes) {
    bytes = std::make_shared<const std::string>(viewer_model(*model));
    etag = entity_tag(*bytes);
    render_cache_.put(key, bytes, etag);
  }
  send_body(req, res, std::move(bytes), "application/json", etag);
}

}  // namespace brdfmap::service
