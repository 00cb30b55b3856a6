#include "daemon/service.h"

#include <sys/socket.h>

#include <chrono>
#include <exception>
#include <set>

#include "daemon/heap_release.h"
#include "daemon/http/head_limits.h"
#include "daemon/http/http_params.h"
#include "daemon/http/problem.h"
#include "daemon/http/server_timing.h"
#include "daemon/http/thread_slice.h"
#include "math/errors.h"

namespace brdfmap::service {
namespace {

/// Start time of the request the current connection thread is serving (pre-routing sets it,
/// the access logger reads it; httplib serves one request per thread at a time).
thread_local std::chrono::steady_clock::time_point t_request_start;
/// This request arrived with further requests behind it in the same read (pipelining).
thread_local bool t_pipelined = false;

bool valid_request_id(const std::string& id) {
  if (id.empty() || id.size() > 128) return false;
  for (char ch : id) {
    const bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') ||
                    (ch >= '0' && ch <= '9') || ch == '.' || ch == '_' || ch == '-';
    if (!ok) return false;
  }
  return true;
}

/// Comparison whose time does not depend on where the strings differ (token checks).
bool constant_time_equal(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::string& longer = a.size() >= b.size() ? a : b;
  for (std::size_t i = 0; i < longer.size(); ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

/// A path as it may appear in the log: printable ASCII only (httplib percent-decodes paths,
/// so a request could otherwise inject line breaks), at most 200 characters.
std::string loggable(const std::string& text) {
  std::string out;
  for (char ch : text.substr(0, 200)) {
    out.push_back(ch >= 0x20 && ch < 0x7f ? ch : '?');
  }
  if (text.size() > 200) out += "...";
  return out;
}

/// The body limit of requests whose body no handler reads.
constexpr std::size_t kUnreadBodyLimit = 65536;

/// POST /v1/fits/{id}/evaluate (the other route that reads a body).
bool is_evaluate_path(const std::string& path) {
  static const std::string prefix = "/v1/fits/", suffix = "/evaluate";
  if (path.size() <= prefix.size() + suffix.size() || path.rfind(prefix, 0) != 0) return false;
  if (path.compare(path.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  const std::string id = path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
  return id.find('/') == std::string::npos;
}

const char* const kAllMethods[] = {"GET", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"};

/// Makes httplib end the connection after this response. Why: when a request body was not
/// read to its end (refused before or while reading), the rest of it must never be parsed as
/// further requests on a keep-alive connection (request smuggling). httplib 0.11.4 ignores a
/// "Connection: close" response header for that, but it closes the connection when a content
/// provider reports failure -- so the body goes out through one that fails after writing it.
void close_after_response(httplib::Response& res) {
  auto body = std::make_shared<std::string>(std::move(res.body));
  res.body.clear();
  const std::string type = res.get_header_value("Content-Type");
  res.headers.erase("Content-Type");  // set_content_provider sets it again
  res.set_content_provider(body->size(), type,
                           [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             sink.write(body->data() + offset, length);
                             return false;
                           });
}

/// What the render and send slots run after each release (heap_release.h).
void release_freed_heap_of_render() { release_freed_heap_beyond(kRetainedFreeHeap); }

}  // namespace

Service::Service(ServerConfig config, std::shared_ptr<spdlog::logger> logger,
                 const JobQueueFactory& make_queue)
    : config_(std::move(config)),
      logger_(std::move(logger)),
      render_cache_(config_.render_cache_bytes),
      render_slots_(config_.render_slots, release_freed_heap_of_render),
      send_slots_(std::max(2, render_slots_.capacity()), release_freed_heap_of_render),
      huge_send_slots_(1, release_freed_heap_of_render),
      huge_parse_slots_(1, release_freed_heap_of_render),
      render_pool_(render_slots_.capacity(), config_.render_nice),
      upload_lane_(render_slots_.capacity(), config_.render_nice, release_freed_heap_of_render) {
  ConnectionGuard::Limits limits;
  limits.head_deadline = std::chrono::seconds(config_.request_timeout_s);
  limits.body_deadline = std::chrono::seconds(config_.body_timeout_s);
  limits.drain_grace = std::chrono::seconds(config_.drain_grace_s);
  guard_ = std::make_unique<ConnectionGuard>(limits, logger_);
  const int max_components = config_.max_components;
  FitRunner runner = [this, max_components](const JobRecord& record, const JobUpload& upload,
                                             const JobProgressSink& progress) {
    std::shared_ptr<const BrdfTable> table = upload.parsed;
    if (!table) table = std::make_shared<const BrdfTable>(parse_job_upload(record, upload.bytes));
    // Why: previews and plots of this job need the same table; keep it for them.
    remember_measured_table(record.id, table);
    FitOutcome outcome = run_fit_job(record, *table, progress, max_components);
    // Why: a large table (a MERL file's 93 MB of samples) is not kept; its plots would parse
    // the stored upload again, per render slot at once (20 plots of two MERL fits: VmRSS
    // +220 MiB). What they draw of it is kept instead, made here while the table is at hand.
    // Stored with the result too (the job store's plot_view), so that a daemon started later
    // draws the plots, and answers a measured preview 409, without parsing the upload again
    // (after a restart the first slice plots of two MERL fits had cost +152 MiB).
    if (!outcome.fit_failed && table->samples.size() * sizeof(BrdfSample) >= kPlotViewTableBytes) {
      try {
        auto view = plot_view(*load_fitted_model(outcome.result_json), *table);
        outcome.plot_view = stored_plot_view(*view, static_cast<bool>(table->grid));
        remember_plot_view(record.id, std::move(view));
      } catch (const std::exception& e) {
        logger_->warn("fit {}: no plot view kept: {}", record.id, e.what());
      }
    }
    return outcome;
  };
  FinishObserver on_finished = [this](const std::string& outcome, double seconds) {
    metrics_.observe_fit(outcome, seconds);
    logger_->info("fit finished: {} after {:.3f} s", outcome, seconds);
  };
  StoreErrorLog on_store_error = [this](const std::string& message) {
    logger_->error("job store: {}", message);
  };
  if (make_queue) {
    jobs_ = make_queue(std::move(runner), std::move(on_finished), std::move(on_store_error));
  } else {
    store_ = std::make_unique<JobStore>(config_.data_dir);
    jobs_ = std::make_unique<JobManager>(*store_, config_.workers, config_.queue_size,
                                         std::move(runner), std::move(on_finished),
                                         std::move(on_store_error));
  }
}

Service::~Service() { stop(); }

void Service::start() {
  for (const auto& problem : jobs_->start()) logger_->warn("job store: {}", problem);
  logger_->info("job store {}: {} jobs, {} queued; {} workers, queue size {}",
                store_ ? config_.data_dir : "postgres", jobs_->job_count(), jobs_->queue_depth(),
                config_.workers, config_.queue_size);
  ready_ = true;
}

void Service::watch_connections(int port) { guard_->start(port); }

void Service::begin_shutdown() {
  stopping_ = true;
  ready_ = false;
  if (jobs_) jobs_->release_waiters();
  guard_->begin_drain();
}

void Service::stop() {
  ready_ = false;
  if (jobs_) jobs_->stop();
  if (guard_) guard_->stop();
  render_pool_.stop();
  upload_lane_.stop();
}

void Service::setup(httplib::Server& server) {
  const auto timeout = static_cast<time_t>(config_.request_timeout_s);
  server.set_read_timeout(timeout, 0);
  server.set_write_timeout(timeout, 0);
  server.set_keep_alive_timeout(5);
  server.set_keep_alive_max_count(100);
  // A backstop only: it applies when Content-Length is present (pre_routing checks first).
  server.set_payload_max_length(config_.max_upload_bytes);
  const auto threads = static_cast<std::size_t>(config_.http_threads);
  // Connection threads meter every request head as httplib reads it (head_limits.h).
  server.new_task_queue = [threads] { return new MeteredTaskQueue(threads); };
  set_head_limits(HeadLimits{}, config_.max_upload_bytes,
                  [this](int fd, const FramingRefusal& refusal) { refuse_request(fd, refusal); });

  server.set_pre_routing_handler(
      [this](const httplib::Request& req, httplib::Response& res) { return pre_routing(req, res); });
  server.set_logger(
      [this](const httplib::Request& req, const httplib::Response& res) { log_request(req, res); });
  // Every answer, whoever wrote it: browsers must not guess another type than the one sent.
  server.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.has_header("X-Content-Type-Options")) res.set_header("X-Content-Type-Options", "nosniff");
  });
  // `Expect: 100-continue`: httplib asks this handler before it sends "100 Continue". The
  // same checks as every request (framing, token, Content-Length limit) decide, so a client
  // that would be refused 401 or 413 gets that answer instead of an invitation to send its body.
  server.set_expect_100_continue_handler(
      [this](const httplib::Request& req, httplib::Response& res) {
        if (pre_routing(req, res) == httplib::Server::HandlerResponse::Handled) return res.status;
        return 100;
      });
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request& req,
                              httplib::Response& res) -> httplib::Server::HandlerResponse {
    // httplib's own answers to a request it could not parse (400, 414) run no pre-routing:
    // give them a request id too, so every answer can be found in the log.
    if (!res.has_header("X-Request-ID")) res.set_header("X-Request-ID", new_job_id());
    if (!res.has_header("X-Content-Type-Options")) res.set_header("X-Content-Type-Options", "nosniff");
    // Only answers that carry no body yet (httplib's own 400/404/413/416...) get the
    // envelope; problem documents written by handlers pass unchanged.
    if (!res.body.empty() || res.content_provider_) return httplib::Server::HandlerResponse::Unhandled;
    const std::string detail =
        res.status == 404 ? "no resource at '" + loggable(req.path) + "' (see api/openapi.yaml)"
                          : std::string(status_title(res.status));
    write_problem(req, res, res.status, res.status == 404 ? "not-found" : "", detail);
    return httplib::Server::HandlerResponse::Handled;
  }));
  server.set_exception_handler(
      [this](const httplib::Request& req, httplib::Response& res, std::exception_ptr error) {
        // Why a fixed detail: exception text may hold paths or data and must not leak into
        // the answer (httplib 0.11.4 would put it into a header).
        std::string what = "unknown exception";
        try {
          if (error) std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        const std::string rid = res.get_header_value("X-Request-ID");
        logger_->error("unhandled exception (request {}): {}", rid, what);
        res.headers.clear();
        res.set_header("X-Request-ID", rid);
        write_problem(req, res, 500, "internal", "internal error; request id " + rid);
      });

  const std::string id = "([^/]+)";
  // The status reads, lists and probes keep the connection threads' short slice; every other
  // request runs on the bulk slice until its answer is sent (thread_slice.h).
  const std::set<std::string> quick = {"/v1/fits", "/v1/fits/{id}", "/livez", "/readyz",
                                       "/metrics", "/", "/openapi.yaml"};
  auto add_get = [&](const std::string& pattern, const std::string& label, Handler handler) {
    routes_.push_back({"GET", pattern, label});
    const bool bulk = quick.count(label) == 0;
    server.Get(pattern, [this, handler, bulk](const httplib::Request& req, httplib::Response& res) {
      if (bulk) begin_bulk_request();
      guarded(req, res, handler);
    });
  };
  auto add_delete = [&](const std::string& pattern, const std::string& label, Handler handler) {
    routes_.push_back({"DELETE", pattern, label});
    server.Delete(pattern, [this, handler](const httplib::Request& req, httplib::Response& res) {
      begin_bulk_request();
      guarded(req, res, handler);
    });
  };
  auto add_post = [&](const std::string& pattern, const std::string& label, BodyHandler handler) {
    routes_.push_back({"POST", pattern, label});
    server.Post(pattern, [this, handler](const httplib::Request& req, httplib::Response& res,
                                         const httplib::ContentReader& reader) {
      begin_bulk_request();
      std::size_t body_bytes = 0;
      guarded(req, res, [&](const httplib::Request& r, httplib::Response& s) {
        const std::string body = read_body(r, reader);
        body_bytes = body.size();
        handler(r, s, body);
      });
      // Why: a large body (up to --max-upload-bytes) freed here stays in the allocator's arenas
      // otherwise (8 evaluations of 200,000 rows: 345 MiB still resident 10 s after).
      if (body_bytes >= kLargeBodyBytes) release_freed_heap_beyond(kRetainedFreeHeap);
      if (res.get_header_value("Connection") == "close") close_after_response(res);
    });
  };
  using namespace std::placeholders;
  add_post("/v1/fits", "/v1/fits", std::bind(&Service::handle_create_fit, this, _1, _2, _3));
  add_get("/v1/fits", "/v1/fits", std::bind(&Service::handle_list_fits, this, _1, _2));
  add_get("/v1/fits/" + id, "/v1/fits/{id}", std::bind(&Service::handle_get_fit, this, _1, _2));
  add_delete("/v1/fits/" + id, "/v1/fits/{id}",
             std::bind(&Service::handle_delete_fit, this, _1, _2));
  add_get("/v1/fits/" + id + "/table", "/v1/fits/{id}/table",
          std::bind(&Service::handle_table, this, _1, _2));
  add_post("/v1/fits/" + id + "/evaluate", "/v1/fits/{id}/evaluate",
           std::bind(&Service::handle_evaluate, this, _1, _2, _3));
  add_get("/v1/fits/" + id + "/preview\\.png", "/v1/fits/{id}/preview.png",
          [this](const httplib::Request& req, httplib::Response& res) {
            handle_preview(req, res, false);
          });
  add_get("/v1/fits/" + id + "/preview\\.exr", "/v1/fits/{id}/preview.exr",
          [this](const httplib::Request& req, httplib::Response& res) {
            handle_preview(req, res, true);
          });
  add_get("/v1/fits/" + id + "/plots/distribution\\.png", "/v1/fits/{id}/plots/distribution.png",
          [this](const httplib::Request& req, httplib::Response& res) {
            handle_plot(req, res, "distribution");
          });
  add_get("/v1/fits/" + id + "/plots/slices\\.png", "/v1/fits/{id}/plots/slices.png",
          [this](const httplib::Request& req, httplib::Response& res) {
            handle_plot(req, res, "slices");
          });
  add_get("/v1/fits/" + id + "/export", "/v1/fits/{id}/export",
          std::bind(&Service::handle_export, this, _1, _2));
  add_get("/v1/fits/" + id + "/model", "/v1/fits/{id}/model",
          std::bind(&Service::handle_model, this, _1, _2));
  add_get("/", "/", std::bind(&Service::handle_viewer, this, _1, _2));
  add_get("/livez", "/livez", std::bind(&Service::handle_livez, this, _1, _2));
  add_get("/readyz", "/readyz", std::bind(&Service::handle_readyz, this, _1, _2));
  add_get("/metrics", "/metrics", std::bind(&Service::handle_metrics, this, _1, _2));
  add_get("/openapi\\.yaml", "/openapi.yaml", std::bind(&Service::handle_openapi, this, _1, _2));

  // 405 with Allow for every known path asked with another method.
  std::map<std::string, std::vector<std::string>> methods_by_pattern;
  std::map<std::string, std::string> label_by_pattern;
  for (const Route& route : routes_) {
    methods_by_pattern[route.pattern].push_back(route.method);
    label_by_pattern[route.pattern] = route.label;
  }
  for (const auto& [pattern, methods] : methods_by_pattern) {
    std::string allow;
    for (const auto& m : methods) allow += (allow.empty() ? "" : ", ") + m + (m == "GET" ? ", HEAD" : "");
    route_patterns_.emplace_back(std::regex(pattern), label_by_pattern[pattern]);
    const Handler not_allowed = [allow](const httplib::Request& req, httplib::Response&) {
      throw ApiError(405, "method-not-allowed",
                     req.method + " is not allowed on " + req.path + "; allowed: " + allow,
                     {{"Allow", allow}});
    };
    auto wrapped = [this, not_allowed](const httplib::Request& req, httplib::Response& res) {
      guarded(req, res, not_allowed);
    };
    for (const char* method : kAllMethods) {
      if (std::find(methods.begin(), methods.end(), method) != methods.end()) continue;
      const std::string m = method;
      if (m == "GET") server.Get(pattern, wrapped);
      if (m == "POST") server.Post(pattern, httplib::Server::Handler(wrapped));
      if (m == "PUT") server.Put(pattern, httplib::Server::Handler(wrapped));
      if (m == "PATCH") server.Patch(pattern, httplib::Server::Handler(wrapped));
      if (m == "DELETE") server.Delete(pattern, httplib::Server::Handler(wrapped));
      if (m == "OPTIONS") server.Options(pattern, wrapped);
    }
  }
}

httplib::Server::HandlerResponse Service::pre_routing(const httplib::Request& req,
                                                      httplib::Response& res) {
  t_request_start = std::chrono::steady_clock::now();
  // Set once: with `Expect: 100-continue` these checks have run already (see setup()).
  if (!res.has_header("X-Request-ID")) {
    std::string request_id = header_as_sent(req, "X-Request-ID");
    if (!valid_request_id(request_id)) request_id = new_job_id();
    res.set_header("X-Request-ID", request_id);
  }

  const bool has_body = req.has_header("Transfer-Encoding") ||
                        (req.has_header("Content-Length") &&
                         req.get_header_value("Content-Length") != "0");
  guard_->head_received(req.remote_addr, req.remote_port, has_body);
  auto reject = [&](int status, const std::string& slug, const std::string& detail) {
    // Why close: the body was not read, so the connection cannot carry another request.
    if (has_body) res.set_header("Connection", "close");
    write_problem(req, res, status, slug, detail);
    if (res.get_header_value("Connection") == "close") close_after_response(res);
    return httplib::Server::HandlerResponse::Handled;
  };

  // Framing first (before authentication): a request whose end is not unambiguous is answered
  // 400 and the connection closed, so no byte after it can run as a further request (request
  // smuggling behind a proxy that reads the framing differently).
  // Pipelined requests: httplib 0.11.4 reads ahead into a buffer that it drops after each
  // request, so the requests behind this one would never be answered and the client would wait
  // for the keep-alive timeout. Answer this one with Connection: close instead; clients retry
  // unanswered pipelined requests on a new connection (RFC 9112, 9.3.2).
  // The framing judge (request_framing.h) has refused any ambiguous request before this runs;
  // it knows where this request ends, so whether bytes of another follow.
  t_pipelined = head_limits_pipelined();
  const std::size_t length_headers = req.get_header_value_count("Content-Length");
  const std::size_t encoding_headers = req.get_header_value_count("Transfer-Encoding");
  const bool no_body_method = req.method == "GET" || req.method == "HEAD" || req.method == "OPTIONS";
  std::string framing;
  if (length_headers > 1) framing = "more than one Content-Length header";
  else if (encoding_headers > 1) framing = "more than one Transfer-Encoding header";
  else if (length_headers && encoding_headers) framing = "both Content-Length and Transfer-Encoding";
  else if (no_body_method && has_body) framing = "a body on " + req.method;
  if (!framing.empty()) {
    res.set_header("Connection", "close");
    return reject(400, "ambiguous-framing",
                  "the request has " + framing + "; its end is ambiguous, so the connection is closed");
  }

  // The viewer's page holds no data (it asks for the token and sends it with every API call).
  const bool viewer_page = req.path == "/" && (req.method == "GET" || req.method == "HEAD");
  if (!config_.token.empty() && req.path != "/livez" && req.path != "/readyz" && !viewer_page) {
    // As sent: httplib percent-decodes header values ("ab%41cd" would match "abAcd").
    const std::string auth = header_as_sent(req, "Authorization");
    const std::string token = bearer_token(auth);  // the scheme is case-insensitive
    const bool ok = !token.empty() && constant_time_equal(token, config_.token);
    if (!ok) {
      res.set_header("WWW-Authenticate", "Bearer realm=\"brdfmapd\"");
      return reject(401, "unauthorized",
                    auth.empty() ? "this service needs 'Authorization: Bearer TOKEN'"
                                 : "the bearer token is not valid");
    }
  }
  if (req.has_header("Content-Encoding")) {
    const std::string encoding = header_as_sent(req, "Content-Encoding");
    if (encoding != "identity") {
      // Why: httplib would inflate a compressed body without any size limit.
      return reject(415, "unsupported-content-encoding",
                    "Content-Encoding '" + loggable(encoding) +
                        "' is not accepted; send the body uncompressed");
    }
  }
  if (req.has_header("Transfer-Encoding")) {
    const std::string te = req.get_header_value("Transfer-Encoding");
    if (req.method != "POST" || te != "chunked") {
      return reject(411, "length-required",
                    "Transfer-Encoding '" + loggable(te) + "' is not accepted on " + req.method +
                        " " + loggable(req.path) + "; send Content-Length");
    }
  }
  const bool body_method = req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
  if (body_method && !req.has_header("Content-Length") && !req.has_header("Transfer-Encoding")) {
    // Why: without either header httplib would read the body until the client closes.
    res.set_header("Connection", "close");
    return reject(411, "length-required", req.method + " needs Content-Length (or chunked)");
  }
  // Only the uploads and evaluate read a body; any other request's body (a 405, a 404) is
  // read and dropped by httplib, so it is bounded small, chunked or not, with or without token.
  const bool takes_body = req.method == "POST" && (req.path == "/v1/fits" || is_evaluate_path(req.path));
  const std::size_t body_limit = takes_body ? config_.max_upload_bytes : kUnreadBodyLimit;
  if (!head_limits_limit_body(body_limit)) {
    // Why here: the first chunk-size line came with the head and was judged against
    // --max-upload-bytes; httplib would read that chunk whole (a 32 MiB one on POST /livez:
    // VmRSS +32 MiB) before the judge saw the next size line.
    return reject(413, "body-too-large",
                  "the chunked body exceeds the limit of " + std::to_string(body_limit) + " bytes" +
                      (takes_body ? " (--max-upload-bytes)" : " on " + req.method + " " + loggable(req.path)));
  }
  if (req.has_header("Content-Length")) {
    const std::string text = req.get_header_value("Content-Length");
    const bool digits = !text.empty() && text.size() <= 19 &&
                        text.find_first_not_of("0123456789") == std::string::npos;
    if (!digits) return reject(400, "bad-content-length", "Content-Length must be a number");
    const unsigned long long length = std::stoull(text);
    if (length > body_limit) {
      return reject(413, "body-too-large",
                    "the body has " + text + " bytes; the limit is " + std::to_string(body_limit) +
                        (takes_body ? " (--max-upload-bytes)" : " on " + req.method + " " +
                                                                     loggable(req.path)));
    }
  }
  return httplib::Server::HandlerResponse::Unhandled;
}

std::string Service::read_body(const httplib::Request& req, const httplib::ContentReader& reader) {
  std::string body;
  bool too_large = false;
  const std::size_t limit = config_.max_upload_bytes;
  // A JSON body (the uploads and evaluate take only objects) is refused at its first byte that
  // is not whitespace or a byte order mark when that is not '{', before the rest is read: a
  // 60 MiB body of '[' had been held whole (VmRSS +63 MiB) for a 400 its first byte decides.
  const bool json_object = media_type(req) == "application/json";
  bool object_seen = !json_object;
  bool not_object = false;
  // Why reserve: grown by doubling, the body's string held its old and new buffers at once
  // when it passed 32 MiB (64 MiB resident for a 43 MiB body). Pages are resident only once
  // written, so a length announced but not sent costs nothing (pre_routing bounds it).
  if (req.has_header("Content-Length")) {
    const std::string length = req.get_header_value("Content-Length");
    if (!length.empty() && length.size() <= 19 && length.find_first_not_of("0123456789") == std::string::npos) {
      body.reserve(static_cast<std::size_t>(std::min<unsigned long long>(std::stoull(length), limit)));
    }
  }
  char first = 0;
  const bool complete = reader([&](const char* data, std::size_t length) {
    // Why count here: chunked bodies carry no Content-Length for the pre-routing check.
    if (body.size() + length > limit) {
      too_large = true;
      return false;
    }
    for (std::size_t i = 0; !object_seen && i < length; ++i) {
      const auto c = static_cast<unsigned char>(data[i]);
      const bool skipped = c == ' ' || c == '\t' || c == '\r' || c == '\n' ||
                           ((c == 0xEF || c == 0xBB || c == 0xBF) && body.size() + i < 3);
      if (skipped) continue;
      if (c != '{') {
        not_object = true;
        first = static_cast<char>(c);
        return false;
      }
      object_seen = true;
    }
    body.append(data, length);
    return true;
  });
  if (not_object) {
    body.clear();
    body.shrink_to_fit();
    const bool evaluate = is_evaluate_path(req.path);
    const std::string begins =
        first >= 0x20 && first < 0x7f ? std::string("'") + first + "'" : std::string("a control byte");
    throw ApiError(400, evaluate ? "bad-directions" : "bad-table",
                   std::string(evaluate ? "directions: expected {\"directions\": [[theta_i, phi_i, "
                                          "theta_o, phi_o], ...]}"
                                        : "upload: expected a JSON object with a \"samples\" array") +
                       "; the body begins with " + begins + " (not read further)",
                   {{"Connection", "close"}});
  }
  if (too_large || !complete) {
    // Why: the refused body's memory (up to the limit) goes back to the system, not to the
    // arenas that keep it (846 MB stayed resident after large refused uploads).
    body.clear();
    body.shrink_to_fit();
    release_freed_heap();
  }
  if (too_large) {
    throw ApiError(413, "body-too-large",
                   "the body exceeds the limit of " + std::to_string(limit) +
                       " bytes (--max-upload-bytes)",
                   {{"Connection", "close"}});
  }
  if (!complete) {
    // Why: a malformed chunk size or a body cut short leaves the connection at an unknown
    // offset; nothing after it may be parsed as a request.
    throw ApiError(400, "bad-framing", "the request body is malformed (chunk size or length)",
                   {{"Connection", "close"}});
  }
  guard_->body_received(req.remote_addr, req.remote_port);
  return body;
}

void Service::guarded(const httplib::Request& req, httplib::Response& res,
                      const Handler& handler) {
  const auto started = std::chrono::steady_clock::now();
  server_timing::begin();
  try {
    handler(req, res);
  } catch (const ApiError& e) {
    write_problem(req, res, e);
  } catch (const FormatError& e) {
    write_problem(req, res, 400, "bad-table", e.what());
  } catch (const InvalidArgument& e) {
    write_problem(req, res, 400, "invalid-argument", e.what());
  } catch (const std::exception& e) {
    const std::string rid = res.get_header_value("X-Request-ID");
    logger_->error("request {} failed: {}", rid, e.what());
    write_problem(req, res, 500, "internal", "internal error; request id " + rid);
  }
  res.set_header("Server-Timing", server_timing::header_value(std::chrono::steady_clock::now() - started));
  if (t_pipelined && res.get_header_value("Connection") != "close") {
    res.set_header("Connection", "close");
    if (!res.content_provider_) close_after_response(res);
  }
}

std::string Service::route_label(const httplib::Request& req) const {
  for (const auto& [pattern, label] : route_patterns_) {
    if (std::regex_match(req.path, pattern)) return label;
  }
  return "unmatched";
}

void Service::refuse_request(int fd, const FramingRefusal& refusal) {
  const int status = refusal.status;
  const std::string request_id = new_job_id();
  const std::string detail =
      refusal.detail + "; the request was not read further and the connection is closed";
  const std::string body =
      nlohmann::json{{"type", "/problems/" + refusal.slug},
                     {"title", status_title(status)},
                     {"status", status},
                     {"detail", detail},
                     {"request_id", request_id}}
          .dump();
  const std::string answer = "HTTP/1.1 " + std::to_string(status) + " " + status_title(status) +
                             "\r\nContent-Type: application/problem+json\r\nX-Request-ID: " +
                             request_id +
                             "\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n"
                             "Content-Length: " +
                             std::to_string(body.size()) + "\r\n\r\n" + body;
  // Best effort: the client may not read it; the connection is closed either way.
  std::size_t sent = 0;
  while (sent < answer.size()) {
    const ssize_t n = ::send(fd, answer.data() + sent, answer.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  metrics_.count_request(status == 400 ? "(request framing)" : "(request head)", "-", status);
  logger_->warn("request refused while read, {}: {} rid={}", status, refusal.detail, request_id);
  // Why: a refused request may have made httplib allocate (a long line, a body so far).
  release_freed_heap();
}

void Service::log_request(const httplib::Request& req, const httplib::Response& res) {
  head_limits_next_request();
  end_bulk_request();  // the answer is sent: wait for the next request on the short slice
  // httplib's own answers (a head it could not parse) never reached pre_routing: no start time.
  const bool timed = t_request_start != std::chrono::steady_clock::time_point{};
  const double ms = timed ? std::chrono::duration<double, std::milli>(
                                std::chrono::steady_clock::now() - t_request_start)
                                .count()
                          : 0.0;
  t_request_start = {};
  guard_->response_sent(req.remote_addr, req.remote_port);
  metrics_.count_request(route_label(req), req.method, res.status);
  // Never the Authorization header or the query: only what identifies the request.
  logger_->info("{} \"{} {}\" {} {} {:.1f}ms rid={}", req.remote_addr, loggable(req.method),
                loggable(req.path), res.status, res.body.size(), ms,
                res.get_header_value("X-Request-ID"));
}

}  // namespace brdfmap::service
