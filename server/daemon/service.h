// Service: the HTTP face of brdfmapd. setup() registers every route, the pre-routing checks
// (request id, bearer token, body limits), the access logger, and the error and exception
// handlers on an httplib::Server; handlers are thin (parse -> fit_backend -> serialise) and
// every error leaves as one RFC 9457 problem document (problem.h).
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <set>
#include <memory>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

#include <httplib.h>
#include <spdlog/spdlog.h>

#include "daemon/http/connection_guard.h"
#include "daemon/jobs/fit_backend.h"
#include "daemon/http/head_limits.h"
#include "daemon/http/problem.h"
#include "daemon/jobs/job_manager.h"
#include "daemon/store/job_store.h"
#include "daemon/http/metrics.h"
#include "daemon/routes/render_cache.h"
#include "daemon/routes/render_flights.h"
#include "daemon/jobs/priority_lane.h"
#include "daemon/jobs/render_pool.h"
#include "daemon/jobs/work_slots.h"
#include "daemon/server_config.h"

namespace brdfmap::service {

/// How long a refused request waited for a slot, for a 503 `busy` detail (" stayed busy for 5 s",
/// or that --render-wait 0 refuses without waiting).
inline std::string busy_wait_text(int wait_s) {
  return wait_s == 0 ? std::string(" was busy (--render-wait 0: no wait)")
                     : " stayed busy for " + std::to_string(wait_s) + " s";
}

/// Makes the JobQueue of a store other than the embedded one (brdfmapd --store postgres), given
/// what runs a fit and what observes the outcomes.
using JobQueueFactory = std::function<std::unique_ptr<JobQueue>(
    FitRunner runner, FinishObserver on_finished, StoreErrorLog on_store_error)>;

class Service {
 public:
  /// Opens the data directory (throws std::runtime_error when it cannot be created), or, with
  /// a `make_queue`, the store that makes (which throws when it cannot be opened).
  Service(ServerConfig config, std::shared_ptr<spdlog::logger> logger,
          const JobQueueFactory& make_queue = {});
  ~Service();

  /// Registers routes and handlers and applies the server-level limits (timeouts, payload
  /// length, connection threads).
  void setup(httplib::Server& server);

  /// Loads the job store and starts the fit workers; readiness turns on.
  void start();
  /// Starts the per-request deadlines on the connections accepted on `port` (after bind).
  void watch_connections(int port);
  /// Readiness off and new uploads refused; idle connections are closed now and the others
  /// after the drain grace (SIGTERM: called before server.stop()).
  void begin_shutdown();
  /// Stops the workers; running fits are left queued on disk.
  void stop();

  const ServerConfig& config() const { return config_; }

 private:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;
  using BodyHandler = std::function<void(const httplib::Request&, httplib::Response&,
                                         const std::string& body)>;
  struct Route {
    std::string method;   ///< GET, POST, DELETE
    std::string pattern;  ///< httplib regex
    std::string label;    ///< metrics label, e.g. "/v1/fits/{id}"
  };

  // Middleware.
  httplib::Server::HandlerResponse pre_routing(const httplib::Request& req,
                                               httplib::Response& res);
  void log_request(const httplib::Request& req, const httplib::Response& res);
  std::string route_label(const httplib::Request& req) const;
  /// Runs a handler, turning every exception into a problem document.
  void guarded(const httplib::Request& req, httplib::Response& res, const Handler& handler);
  /// Reads the body through a counting content reader (limit: max_upload_bytes).
  std::string read_body(const httplib::Request& req, const httplib::ContentReader& reader);

  // Handlers of the job resources and the probes (service_routes.cpp).
  void handle_create_fit(const httplib::Request& req, httplib::Response& res,
                         const std::string& body);
  void handle_list_fits(const httplib::Request& req, httplib::Response& res);
  void handle_get_fit(const httplib::Request& req, httplib::Response& res);
  void handle_delete_fit(const httplib::Request& req, httplib::Response& res);
  void handle_livez(const httplib::Request& req, httplib::Response& res);
  void handle_readyz(const httplib::Request& req, httplib::Response& res);
  void handle_metrics(const httplib::Request& req, httplib::Response& res);
  void handle_openapi(const httplib::Request& req, httplib::Response& res);
  // Handlers of the results of finished fits (result_routes.cpp).
  void handle_table(const httplib::Request& req, httplib::Response& res);
  void handle_evaluate(const httplib::Request& req, httplib::Response& res,
                       const std::string& body);
  void handle_preview(const httplib::Request& req, httplib::Response& res, bool exr);
  void handle_plot(const httplib::Request& req, httplib::Response& res, const std::string& kind);
  void handle_export(const httplib::Request& req, httplib::Response& res);  ///< export_routes.cpp
  void handle_model(const httplib::Request& req, httplib::Response& res);
  /// The web viewer's page (viewer_routes.cpp): served without the token, which it asks for.
  void handle_viewer(const httplib::Request& req, httplib::Response& res);

  // Caches and helpers shared by the handlers (result_routes.cpp, service_routes.cpp).
  /// The job resource as compact JSON text (routes/job_document.h), with `result_json` (the
  /// job's fit.json) as its result when given and the job finished other than cancelled.
  std::string job_json(const JobSnapshot& job,
                       const std::optional<std::string>& result_json = std::nullopt) const;
  /// The compact text of a job's result document (throws when it is not JSON), kept for up to
  /// 64 jobs (when full, the entry of the smallest job id gives way: not the least recently
  /// used): a result is written once, and a status read would otherwise compact the same 6 KB
  /// document every time. A hit needs the very same document text.
  std::string compact_result(const std::string& job_id, const std::string& document) const;
  /// The fitted model of a succeeded job (404 / 409 problems otherwise), cached in memory.
  std::shared_ptr<const FittedModel> fitted_model(const std::string& id);
  /// The parsed upload of a job, cached in memory (the last few).
  std::shared_ptr<const BrdfTable> measured_table(const std::string& id);
  /// Puts a job's parsed upload into the measured_table cache.
  void remember_measured_table(const std::string& id, std::shared_ptr<const BrdfTable> table);
  /// The plot view (fit_backend.h plot_view) of a job kept in place of its measured table, or
  /// null; views of the last kPlotViews jobs whose tables have kPlotViewTableBytes of samples or
  /// more are kept, made when their fit ends (or their table is parsed for a plot).
  std::shared_ptr<const DistributionView> remembered_plot_view(const std::string& id);
  void remember_plot_view(const std::string& id, std::shared_ptr<const DistributionView> view);
  void forget_job(const std::string& id);
  /// Answers and logs a request refused while it was read (head_limits.h): a head past a limit
  /// (414 / 431), ambiguous framing (400), a chunked body past its limit (413).
  void refuse_request(int fd, const FramingRefusal& refusal);
  /// A render slot (WorkSlots) for one preview, plot or table; 503 when none frees in time.
  WorkSlots::Lease render_slot();
  /// Takes a render slot (503 as render_slot()), then runs `work` on the render threads
  /// (RenderPool, at --render-nice) while this connection thread waits; the slot is held until
  /// the work ends. 503 `client-gone` when the client closes its connection meanwhile (work not
  /// started is dropped). `work` must own what it uses: it may outlive the request.
  template <class Work>
  auto render_off_thread(Work work) -> decltype(work()) {
    // Captured by the task alone: the slot is given back on the render thread when the work
    // ends, also when its client has left.
    auto slot = std::make_shared<WorkSlots::Lease>(render_slot());
    try {
      return render_pool_.run([slot = std::move(slot), work = std::move(work)]() mutable { return work(); },
                              [] { return head_limits_client_gone(); });
    } catch (const RenderAbandoned& e) {
      throw render_abandoned(e);
    }
  }
  /// Runs `work` (the parse of an upload) on the upload lane (PriorityLane, --render-slots
  /// threads at --render-nice) while this connection thread waits: 503 `busy` when no lane
  /// slot frees within --render-wait (at once with --render-wait 0), 503 `client-gone` when
  /// the client left meanwhile; what `work` throws (a 400) is rethrown. `work` may use what
  /// the caller owns.
  template <class Work>
  auto upload_off_thread(Work work) -> decltype(work()) {
    try {
      return upload_lane_.run(std::move(work), std::chrono::seconds(config_.render_wait_s),
                              [] { return head_limits_client_gone(); });
    } catch (const LaneBusy&) {
      throw ApiError(503, "busy",
                     "every upload parse slot (" + std::to_string(upload_lane_.threads()) +
                         ", --render-slots)" + busy_wait_text(config_.render_wait_s) +
                         "; nothing was stored; retry later",
                     {{"Retry-After", "2"}});
    } catch (const RenderAbandoned& e) {
      throw render_abandoned(e);
    }
  }
  /// The bytes of `key` from the render cache, or made by `work` on the render threads
  /// (render_off_thread) and cached, once for all the requests that miss the cache meanwhile
  /// (RenderFlights: the others wait without a render slot and get the same bytes, or the
  /// same error). 503 `client-gone` when this request's client leaves while it waits.
  template <class Work>
  RenderFlights::Rendered cached_render(const std::string& key, Work work) {
    const auto make = [&]() -> RenderFlights::Rendered {
      RenderFlights::Rendered made;
      made.bytes = render_cache_.get(key, &made.etag);
      if (made.bytes) return made;
      made.bytes = render_off_thread(work);
      made.etag = entity_tag(*made.bytes);
      render_cache_.put(key, made.bytes, made.etag);
      return made;
    };
    try {
      return render_flights_.run(key, make, &Service::outcome_is_shared,
                                 [] { return head_limits_client_gone(); });
    } catch (const FlightAbandoned& e) {
      throw ApiError(503, "client-gone", std::string(e.what()) + "; nothing is delivered");
    }
  }
  /// Whether a render's failure holds for the requests that waited for it: all but the 503
  /// client-gone of a leader whose own client left.
  static bool outcome_is_shared(const std::exception_ptr& error);
  /// The 503 problem of a render its client left (or that shutdown dropped).
  static ApiError render_abandoned(const RenderAbandoned& e);
  /// Sends shared bytes through a content provider (a reference per connection, not a copy),
  /// with `etag` as its ETag (304 on If-None-Match; none when empty: entity_tag() makes one);
  /// bodies of kLargeBodyBytes or more hold a send slot until they are sent (503 when none
  /// frees within --render-wait).
  void send_body(const httplib::Request& req, httplib::Response& res,
                 std::shared_ptr<const std::string> bytes, const std::string& content_type,
                 const std::string& etag, std::shared_ptr<WorkSlots::Lease> lease = nullptr);
  /// Sends an answer made piece by piece with chunked transfer coding: `piece(i)` for i = 0 ..
  /// `count` - 1, each made on the render threads under a render slot (render_off_thread) once
  /// the connection has sent the one before, so that a connection holds one piece at a time
  /// whatever the whole answer's size (a table at the 2,000,000-sample cap is 200 MB of JSON).
  /// `piece` must own what it uses. A piece that cannot be made (every render slot busy past
  /// --render-wait, the client gone) ends the connection without the last chunk.
  void stream_pieces(const httplib::Request& req, httplib::Response& res, const std::string& content_type,
                     std::size_t count, std::function<std::string(std::size_t)> piece);
  /// The ETag of a body: a quoted hash of its bytes, made once with the body (the render
  /// cache keeps it beside the bytes).
  static std::string entity_tag(const std::string& bytes);
  /// A send slot for a body of about `bytes`, taken before a response known to be large is
  /// made; 503 as render_slot(). Bodies of kHugeBodyBytes or more (a MERL table) share one slot
  /// of their own, so clients that do not read hold at most one of them.
  std::shared_ptr<WorkSlots::Lease> send_slot(std::size_t bytes);
  static constexpr std::size_t kLargeBodyBytes = 4u << 20;
  static constexpr std::size_t kHugeBodyBytes = 16u << 20;
  /// Parsed uploads kept for previews and plots (measured_table), in bytes of samples.
  static constexpr std::size_t kMeasuredTableBudget = 64u << 20;
  /// Tables with this many bytes of samples or more get a plot view kept (remember_plot_view).
  static constexpr std::size_t kPlotViewTableBytes = 4u << 20;
  static constexpr std::size_t kPlotViews = 64;

  ServerConfig config_;
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<JobStore> store_;  ///< the embedded store; null with another JobQueue
  Metrics metrics_;
  RenderCache render_cache_;
  RenderFlights render_flights_;  ///< concurrent identical misses rendered once (cached_render)
  RenderFlights export_flights_;  ///< concurrent identical exports made once (handle_export)
  WorkSlots render_slots_;
  WorkSlots send_slots_;  ///< large responses being sent (send_body)
  WorkSlots huge_send_slots_;  ///< responses of kHugeBodyBytes or more being sent (one)
  WorkSlots huge_parse_slots_;  ///< stored uploads of kHugeBodyBytes or more being parsed (one)
  std::unique_ptr<JobQueue> jobs_;
  std::unique_ptr<ConnectionGuard> guard_;
  std::atomic<bool> ready_{false};
  std::atomic<bool> stopping_{false};
  std::vector<Route> routes_;
  std::vector<std::pair<std::regex, std::string>> route_patterns_;  ///< for labels

  std::mutex models_mutex_;
  std::map<std::string, std::shared_ptr<const FittedModel>> models_;
  std::map<std::string, std::shared_ptr<const BrdfTable>> tables_;
  std::map<std::string, std::shared_ptr<const DistributionView>> views_;  ///< remember_plot_view
  /// Jobs whose upload is known not to be gridded (source=measured answers 409 without a parse).
  std::set<std::string> ungridded_;
  /// compact_result's cache: job id -> (the document as stored, its compact text).
  mutable std::mutex results_mutex_;
  mutable std::map<std::string, std::pair<std::string, std::string>> compact_results_;
  /// Last: destroyed (and joined) first, before anything its work refers to.
  RenderPool render_pool_;
  /// The parses of uploads (upload_off_thread); their callers wait for them.
  PriorityLane upload_lane_;
};

}  // namespace brdfmap::service
