// The HTTP suite: every endpoint and documented error status of api/openapi.yaml, spoken to
// the real brdfmapd (a child on an ephemeral loopback port, or BRDFMAP_TEST_URL such as the
// container) with a real client; JSON bodies are checked against the spec's schemas.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "service_harness.h"
#include "table/rgl_test_file.h"

#include "export/rgl_writer.h"
#include "formats/rgl_format.h"
#include "synth/analytic_brdfs.h"

using namespace brdfmap::service_test;
using nlohmann::json;

namespace {

/// Posts a table and returns the answer.
httplib::Result post_table(httplib::Client& client, const std::string& body,
                           const std::string& query = kFastFit,
                           const std::string& type = "text/csv", httplib::Headers headers = {}) {
  return client.Post(("/v1/fits?" + query).c_str(), headers, body, type.c_str());
}

void require_conforms(const std::string& path, const std::string& method,
                      const httplib::Result& res) {
  const auto problems = SpecChecker::instance().check(path, method, res);
  INFO(join_problems(problems));
  CHECK(problems.empty());
}

/// The problem document of an error answer, checked against the spec.
json require_problem(const std::string& path, const std::string& method,
                     const httplib::Result& res, int status) {
  REQUIRE(res);
  INFO(res->body);
  REQUIRE(res->status == status);
  REQUIRE(res->get_header_value("Content-Type") == "application/problem+json");
  require_conforms(path, method, res);
  const json doc = json::parse(res->body);
  CHECK(doc.at("status") == status);
  CHECK(!doc.at("detail").get<std::string>().empty());
  return doc;
}

/// One fit shared by the result tests (fitted once per test process).
const std::string& shared_fit_id() {
  static const std::string id = [] {
    auto client = make_client(suite_target());
    const auto res = post_table(*client, synthetic_csv(0));
    if (!res || res->status != 202) throw std::runtime_error("POST /v1/fits failed");
    const std::string fit_id = json::parse(res->body).at("id");
    const json done = wait_finished(*client, fit_id);
    if (done.at("status") != "succeeded") {
      throw std::runtime_error("the shared fit did not succeed: " + done.dump());
    }
    return fit_id;
  }();
  return id;
}

bool is_png(const std::string& bytes) { return bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0; }

}  // namespace

TEST_CASE("probes: livez, readyz and metrics answer as documented", "[http]") {
  auto client = make_client(suite_target());
  const auto live = client->Get("/livez");
  REQUIRE(live);
  CHECK(live->status == 200);
  require_conforms("/livez", "GET", live);
  const auto ready = client->Get("/readyz");
  REQUIRE(ready);
  CHECK(ready->status == 200);
  require_conforms("/readyz", "GET", ready);
  // A request is counted once its answer is written, which the client may see first: the
  // counter of the /livez above may show up a scrape later on a busy machine.
  const char* livez_counter = "brdfmap_http_requests_total{route=\"/livez\",method=\"GET\",status=\"200\"}";
  auto metrics = client->Get("/metrics");
  for (int attempt = 0; attempt < 40 && metrics && metrics->body.find(livez_counter) == std::string::npos; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    metrics = client->Get("/metrics");
  }
  REQUIRE(metrics);
  CHECK(metrics->status == 200);
  CHECK(metrics->get_header_value("Content-Type").rfind("text/plain", 0) == 0);
  for (const char* name : {"brdfmap_http_requests_total{route=\"/livez\",method=\"GET\",status=\"200\"}",
                           "brdfmap_queue_depth ", "brdfmap_fits_running ",
                           "brdfmap_fit_duration_seconds_bucket{le=\"+Inf\"}",
                           "brdfmap_fits_total{outcome=\"succeeded\"}"}) {
    INFO(name);
    CHECK(metrics->body.find(name) != std::string::npos);
  }
}

TEST_CASE("the service serves its own API description", "[http]") {
  auto client = make_client(suite_target());
  const auto spec = client->Get("/openapi.yaml");
  REQUIRE(spec);
  CHECK(spec->status == 200);
  require_conforms("/openapi.yaml", "GET", spec);
  CHECK(spec->get_header_value("Content-Type") == "application/yaml");
  std::ifstream file(std::string(BRDFMAP_SOURCE_DIR) + "/api/openapi.yaml", std::ios::binary);
  const std::string expected((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  REQUIRE(!expected.empty());
  CHECK(spec->body == expected);
  require_problem("/openapi.yaml", "GET", client->Get("/openapi.yaml?version=2"), 400);
}

TEST_CASE("errors: unknown paths, wrong methods and bad parameters are problem documents",
          "[http]") {
  auto client = make_client(suite_target());
  SECTION("404 for an unknown path") {
    const auto res = client->Get("/v2/nothing");
    REQUIRE(res);
    CHECK(res->status == 404);
    CHECK(res->get_header_value("Content-Type") == "application/problem+json");
    CHECK(json::parse(res->body).at("status") == 404);
  }
  SECTION("404 for an unknown or malformed fit id") {
    require_problem("/v1/fits/{id}", "GET", client->Get("/v1/fits/0123456789abcdef"), 404);
    require_problem("/v1/fits/{id}", "GET", client->Get("/v1/fits/not-an-id"), 404);
    require_problem("/v1/fits/{id}/table", "GET", client->Get("/v1/fits/0123456789abcdef/table"), 404);
    require_problem("/v1/fits/{id}", "DELETE", client->Delete("/v1/fits/0123456789abcdef"), 404);
  }
  SECTION("405 with Allow for a known path and another method") {
    const auto res = client->Put("/v1/fits", "x", "text/plain");
    const json doc = require_problem("/v1/fits", "PUT", res, 405);
    const std::string allow = res->get_header_value("Allow");
    CHECK(allow.find("POST") != std::string::npos);
    CHECK(allow.find("GET") != std::string::npos);
    const auto del = client->Delete("/livez");
    REQUIRE(del);
    CHECK(del->status == 405);
  }
  SECTION("400 for an unknown or malformed query parameter") {
    require_problem("/v1/fits", "GET", client->Get("/v1/fits?colour=red"), 400);
    require_problem("/v1/fits", "GET", client->Get("/v1/fits?limit=0"), 400);
    const json doc = require_problem("/v1/fits", "POST",
                                     post_table(*client, synthetic_csv(), "quality=ultra"), 400);
    CHECK(doc.at("detail").get<std::string>().find("quality") != std::string::npos);
    require_problem("/v1/fits", "POST", post_table(*client, synthetic_csv(), "M=100000"), 400);
    require_problem("/v1/fits", "POST", post_table(*client, synthetic_csv(), "bogus=1"), 400);
  }
  SECTION("400 for a malformed table names the line") {
    const std::string bad = "theta_i,phi_i,theta_o,phi_o,r,g,b\n0,0,0,0,1,1,1\n0,0,oops\n";
    const json doc = require_problem("/v1/fits", "POST", post_table(*client, bad), 400);
    CHECK(doc.at("detail").get<std::string>().find("line 3") != std::string::npos);
    require_problem("/v1/fits", "POST", post_table(*client, "{\"samples\": 5}", kFastFit, "application/json"), 400);
    require_problem("/v1/fits", "POST", post_table(*client, "", kFastFit), 400);
  }
  SECTION("400 texts about the table name what a request can change, never a CLI flag") {
    // The format: an undetectable body (the fix is the format query parameter).
    const json unknown = require_problem("/v1/fits", "POST",
                                         post_table(*client, "garbage bytes", kFastFit, "application/octet-stream"), 400);
    const std::string unknown_detail = unknown.at("detail");
    CHECK(unknown_detail.find("name the format") != std::string::npos);
    CHECK(unknown_detail.find("--") == std::string::npos);
    // The channels: ASTM value columns that mix wavelengths with other names.
    const std::string mixed = "NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,phi_s,465nm,G,B\n\n0,0,0,0,1,1,1\n";
    const json channels = require_problem("/v1/fits", "POST",
                                          post_table(*client, mixed, kFastFit, "application/octet-stream"), 400);
    const std::string channels_detail = channels.at("detail");
    INFO(channels_detail);
    CHECK(channels_detail.find("mixes") != std::string::npos);
    CHECK(channels_detail.find("--") == std::string::npos);
  }
  SECTION("415 for an unsupported media type or a compressed body") {
    require_problem("/v1/fits", "POST", post_table(*client, synthetic_csv(), kFastFit, "text/plain"), 415);
    const httplib::Headers gzip = {{"Content-Encoding", "gzip"}};
    require_problem("/v1/fits", "POST", post_table(*client, synthetic_csv(), kFastFit, "text/csv", gzip), 415);
  }
  SECTION("the request id is echoed, and generated when absent") {
    const auto res = client->Get("/v1/fits/0123456789abcdef", {{"X-Request-ID", "trace-42.a_b"}});
    REQUIRE(res);
    CHECK(res->get_header_value("X-Request-ID") == "trace-42.a_b");
    CHECK(json::parse(res->body).at("request_id") == "trace-42.a_b");
    const auto generated = client->Get("/livez", {{"X-Request-ID", "bad id with spaces"}});
    REQUIRE(generated);
    CHECK(generated->get_header_value("X-Request-ID").size() == 16);
  }
  SECTION("every handler's answer carries its time in Server-Timing, the database's part within it") {
    // A 404 of a status read: the handler asked the store (the database with --store postgres).
    const auto res = client->Get("/v1/fits/0123456789abcdef");
    REQUIRE(res);
    const std::string timing = res->get_header_value("Server-Timing");
    INFO(timing);
    std::smatch m;
    REQUIRE(std::regex_match(timing, m, std::regex(R"(app;dur=([0-9]+\.[0-9]{3})(, db;dur=([0-9]+\.[0-9]{3}))?)")));
    if (m[3].matched) CHECK(std::stod(m[3].str()) <= std::stod(m[1].str()));
    const auto live = client->Get("/livez");
    REQUIRE(live);
    CHECK(std::regex_match(live->get_header_value("Server-Timing"), std::regex(R"(app;dur=[0-9]+\.[0-9]{3})")));
  }
}

TEST_CASE("fits: upload, poll, parameters, listing and removal", "[http]") {
  auto client = make_client(suite_target());
  const auto res = post_table(*client, synthetic_csv(1));
  REQUIRE(res);
  INFO(res->body);
  REQUIRE(res->status == 202);
  require_conforms("/v1/fits", "POST", res);
  const json accepted = json::parse(res->body);
  const std::string id = accepted.at("id");
  CHECK(res->get_header_value("Location") == "/v1/fits/" + id);
  CHECK(accepted.at("options").at("quality") == "draft");
  CHECK(accepted.at("source").at("format") == "csv");

  const json done = wait_finished(*client, id);
  INFO(done.dump());
  REQUIRE(done.at("status") == "succeeded");
  const auto got = client->Get(("/v1/fits/" + id).c_str());
  require_conforms("/v1/fits/{id}", "GET", got);
  const json fit = json::parse(got->body);
  CHECK(fit.at("result").contains("parameters"));
  CHECK(fit.at("result").contains("diagnostics"));
  CHECK(fit.at("duration_seconds").get<double>() >= 0.0);
  CHECK(!fit.contains("progress"));

  const auto list = client->Get("/v1/fits?status=succeeded");
  REQUIRE(list);
  require_conforms("/v1/fits", "GET", list);
  std::set<std::string> ids;
  const json listed = json::parse(list->body);
  for (const auto& f : listed.at("fits")) {
    CHECK(f.at("status") == "succeeded");
    CHECK(!f.contains("result"));
    ids.insert(f.at("id").get<std::string>());
  }
  CHECK(ids.count(id) == 1);

  const auto removed = client->Delete(("/v1/fits/" + id).c_str());
  REQUIRE(removed);
  CHECK(removed->status == 204);
  require_problem("/v1/fits/{id}", "GET", client->Get(("/v1/fits/" + id).c_str()), 404);
}

namespace {

/// One GET /v1/fits page: its ids and its next link ("" when there is none), spec-checked.
std::pair<std::vector<std::string>, std::string> list_page(httplib::Client& client,
                                                           const std::string& url) {
  const auto res = client.Get(url.c_str());
  REQUIRE(res);
  INFO(url << ": " << res->body.substr(0, 400));
  REQUIRE(res->status == 200);
  require_conforms("/v1/fits", "GET", res);
  const json doc = json::parse(res->body);
  std::vector<std::string> ids;
  for (const auto& f : doc.at("fits")) ids.push_back(f.at("id").get<std::string>());
  std::string next;
  if (doc.contains("links")) next = doc.at("links").at("next").get<std::string>();
  return {ids, next};
}

}  // namespace

TEST_CASE("fits: list pages meet at their boundary, survive a deletion, end empty, refuse a gone cursor",
          "[http]") {
  auto client = make_client(suite_target());
  // Fits that fail at once (no sample above the horizon): finished, so one DELETE removes them.
  const std::string horizon =
      "theta_i,phi_i,theta_o,phi_o,r,g,b\n90,0,90,180,0.5,0.5,0.5\n90,0,90,90,0.5,0.5,0.5\n";
  std::set<std::string> mine;
  for (int k = 0; k < 5; ++k) {
    const auto res = post_table(*client, horizon, kFastFit);
    REQUIRE(res);
    REQUIRE(res->status == 202);
    const std::string id = json::parse(res->body).at("id").get<std::string>();
    REQUIRE(wait_finished(*client, id).at("status") == "failed");
    mine.insert(id);
  }
  // The whole list in one page is the order every smaller page must follow.
  const auto [all, none] = list_page(*client, "/v1/fits?limit=1000");
  REQUIRE(none.empty());
  const std::size_t n = all.size();
  REQUIRE(n >= 5);
  REQUIRE(std::set<std::string>(all.begin(), all.begin() + 5) == mine);  // the newest five
  std::vector<std::string> walked;
  std::string next = "/v1/fits?limit=2";
  while (!next.empty()) {
    const auto [ids, link] = list_page(*client, next);
    REQUIRE(ids.size() <= 2);
    walked.insert(walked.end(), ids.begin(), ids.end());
    // A next link exactly when more follow, naming the page's last fit and keeping the limit.
    CHECK(link.empty() == (walked.size() == n));
    if (!link.empty()) CHECK(link == "/v1/fits?limit=2&after=" + ids.back());
    next = link;
    REQUIRE(walked.size() <= n);
  }
  CHECK(walked == all);
  // The boundary: exactly `limit` left is one page without a next link; one fewer has one.
  CHECK(list_page(*client, "/v1/fits?limit=2&after=" + all[n - 3]) ==
        std::make_pair(std::vector<std::string>{all[n - 2], all[n - 1]}, std::string()));
  CHECK(list_page(*client, "/v1/fits?limit=1&after=" + all[n - 3]) ==
        std::make_pair(std::vector<std::string>{all[n - 2]}, "/v1/fits?limit=1&after=" + all[n - 2]));
  // After the last fit: an empty page, no next link.
  CHECK(list_page(*client, "/v1/fits?after=" + all[n - 1]) ==
        std::make_pair(std::vector<std::string>{}, std::string()));
  // A fit deleted between two pages is left out of the second; nothing else moves.
  const auto [first, first_next] = list_page(*client, "/v1/fits?limit=2");
  REQUIRE(first == std::vector<std::string>{all[0], all[1]});
  REQUIRE(client->Delete(("/v1/fits/" + all[2]).c_str())->status == 204);
  CHECK(list_page(*client, first_next).first == std::vector<std::string>{all[3], all[4]});
  // The cursor itself deleted: 400, as documented, naming the parameter.
  REQUIRE(client->Delete(("/v1/fits/" + all[1]).c_str())->status == 204);
  const json gone = require_problem("/v1/fits", "GET", client->Get(first_next.c_str()), 400);
  CHECK(gone.at("detail").get<std::string>().find("'after'") != std::string::npos);
  require_problem("/v1/fits", "GET", client->Get("/v1/fits?after=0123456789ABCDEF"), 400);
}

TEST_CASE("fits: an RGL .bsdf upload is detected, read and fitted", "[http]") {
  auto client = make_client(suite_target());
  // A glossy GGX written as a small RGL tensor file (as the viewer sends any file: octet-stream).
  const std::string bsdf = brdfmap::test::small_ggx_bsdf();
  const auto posted = post_table(*client, bsdf, kFastFit, "application/octet-stream");
  REQUIRE(posted);
  INFO(posted->body.substr(0, 400));
  REQUIRE(posted->status == 202);
  const json accepted = json::parse(posted->body);
  const json done = wait_finished(*client, accepted.at("id"));
  INFO(done.dump().substr(0, 600));
  REQUIRE(done.at("status") == "succeeded");
  // The samples are the file's value-grid nodes above the horizon (8 slices of 24 x 24).
  const json& result = done.at("result");
  CHECK(result.at("diagnostics").at("observed_samples").get<int>() > 3000);
  CHECK(result.at("diagnostics").at("observed_samples").get<int>() < 8 * 24 * 24);
  // The fit reproduces the file's GGX: its diffuse albedo comes back.
  const json rho_d = result.at("parameters").at("rho_d");
  CHECK(rho_d.at(0).get<double>() == Approx(0.3).epsilon(0.02));
  CHECK(rho_d.at(1).get<double>() == Approx(0.2).epsilon(0.02));
  CHECK(rho_d.at(2).get<double>() == Approx(0.1).epsilon(0.02));
}

TEST_CASE("fits: JSON and octet-stream uploads are accepted with their formats", "[http]") {
  auto client = make_client(suite_target());
  const auto as_json = post_table(*client, synthetic_json(), kFastFit, "application/json");
  REQUIRE(as_json);
  INFO(as_json->body);
  CHECK(as_json->status == 202);
  CHECK(json::parse(as_json->body).at("source").at("format") == "json");
  const auto as_bytes = post_table(*client, synthetic_csv(2), std::string(kFastFit) + "&format=csv",
                                   "application/octet-stream");
  REQUIRE(as_bytes);
  CHECK(as_bytes->status == 202);
  const auto contradiction =
      post_table(*client, synthetic_csv(2), std::string(kFastFit) + "&format=utia");
  require_problem("/v1/fits", "POST", contradiction, 400);
  for (const auto* r : {&as_json, &as_bytes}) {
    const std::string id = json::parse((*r)->body).at("id");
    wait_finished(*client, id);
    client->Delete(("/v1/fits/" + id).c_str());
  }
}

TEST_CASE("fits: Idempotency-Key replays the first job and rejects a different body", "[http]") {
  auto client = make_client(suite_target());
  const std::string key = "test-key-" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
  const httplib::Headers headers = {{"Idempotency-Key", key}};
  const auto first = post_table(*client, synthetic_csv(3), kFastFit, "text/csv", headers);
  REQUIRE(first);
  REQUIRE(first->status == 202);
  const auto again = post_table(*client, synthetic_csv(3), kFastFit, "text/csv", headers);
  REQUIRE(again);
  CHECK(again->status == 200);
  CHECK(again->get_header_value("Idempotent-Replayed") == "true");
  require_conforms("/v1/fits", "POST", again);
  const std::string id = json::parse(first->body).at("id");
  CHECK(json::parse(again->body).at("id") == id);
  require_problem("/v1/fits", "POST", post_table(*client, synthetic_csv(4), kFastFit, "text/csv", headers), 422);
  wait_finished(*client, id);
  client->Delete(("/v1/fits/" + id).c_str());
}

TEST_CASE("fits: Prefer wait returns the finished resource", "[http]") {
  auto client = make_client(suite_target());
  const auto res = post_table(*client, synthetic_csv(5), kFastFit, "text/csv", {{"Prefer", "wait=60"}});
  REQUIRE(res);
  INFO(res->body);
  CHECK(res->get_header_value("Preference-Applied") == "wait=60");
  const json doc = json::parse(res->body);
  // 200 exactly when the fit finished within the wait, 202 otherwise.
  const bool finished = doc.at("status") != "queued" && doc.at("status") != "running";
  CHECK(res->status == (finished ? 200 : 202));
  require_conforms("/v1/fits", "POST", res);
  wait_finished(*client, doc.at("id"));
  client->Delete(("/v1/fits/" + doc.at("id").get<std::string>()).c_str());
}

TEST_CASE("results: reconstructed tables in csv, json and utia", "[http]") {
  auto client = make_client(suite_target());
  const std::string base = "/v1/fits/" + shared_fit_id() + "/table";
  const auto csv = client->Get(base.c_str());
  REQUIRE(csv);
  REQUIRE(csv->status == 200);
  CHECK(csv->get_header_value("Content-Type") == "text/csv");
  std::istringstream lines(csv->body);
  std::string line;
  std::size_t rows = 0;
  bool header_ok = false;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_ok) {
      header_ok = line == "theta_i,phi_i,theta_o,phi_o,r,g,b";
      continue;
    }
    ++rows;
  }
  CHECK(header_ok);
  CHECK(rows == 6u * 24u * 6u * 24u);  // defaults: theta 0..75 step 15, phi step 15

  const auto coarse = client->Get((base + "?format=json&theta_step=30&phi_step=90&theta_max=60").c_str());
  REQUIRE(coarse);
  REQUIRE(coarse->status == 200);
  require_conforms("/v1/fits/{id}/table", "GET", coarse);
  CHECK(json::parse(coarse->body).at("samples").size() == 3u * 4u * 3u * 4u);

  const auto utia = client->Get((base + "?format=utia").c_str());
  REQUIRE(utia);
  REQUIRE(utia->status == 200);
  CHECK(utia->body.size() == 1990656u);
  require_problem("/v1/fits/{id}/table", "GET", client->Get((base + "?format=utia&phi_step=15").c_str()), 400);
  require_problem("/v1/fits/{id}/table", "GET", client->Get((base + "?format=xml").c_str()), 400);
  require_problem("/v1/fits/{id}/table", "GET", client->Get((base + "?theta_step=0.5&phi_step=0.5").c_str()), 400);
}

TEST_CASE("results: evaluate in CSV and JSON", "[http]") {
  auto client = make_client(suite_target());
  const std::string path = "/v1/fits/" + shared_fit_id() + "/evaluate";
  const auto csv = client->Post(path.c_str(), "theta_i,phi_i,theta_o,phi_o\n30,0,30,180\n45,90,20,270\n", "text/csv");
  REQUIRE(csv);
  INFO(csv->body);
  REQUIRE(csv->status == 200);
  std::istringstream lines(csv->body);
  std::string header, row;
  std::getline(lines, header);
  CHECK(header == "theta_i,phi_i,theta_o,phi_o,r,g,b");
  int rows = 0;
  double first_r = 0.0;
  while (std::getline(lines, row)) {
    if (row.empty()) continue;
    ++rows;
    std::vector<double> fields;
    std::istringstream cells(row);
    std::string cell;
    while (std::getline(cells, cell, ',')) fields.push_back(std::stod(cell));
    REQUIRE(fields.size() == 7);
    if (rows == 1) first_r = fields[4];
    for (int c = 4; c < 7; ++c) CHECK((std::isfinite(fields[c]) && fields[c] > 0.0));
  }
  CHECK(rows == 2);

  const auto js = client->Post(path.c_str(), R"({"directions": [[30, 0, 30, 180]]})", "application/json");
  REQUIRE(js);
  REQUIRE(js->status == 200);
  require_conforms("/v1/fits/{id}/evaluate", "POST", js);
  const json values = json::parse(js->body).at("values");
  REQUIRE(values.size() == 1);
  // The same direction pair through CSV and JSON gives the same value.
  CHECK(values[0][0].get<double>() == Approx(first_r).epsilon(1e-6));
  // read=measured applies the fit's measured response: this synthetic fit has none, so the
  // values are the material's; an unknown reading is refused.
  const auto measured = client->Post((path + "?read=measured").c_str(), R"({"directions": [[30, 0, 30, 180]]})",
                                     "application/json");
  REQUIRE(measured);
  REQUIRE(measured->status == 200);
  CHECK(json::parse(measured->body).at("values")[0][0].get<double>() == values[0][0].get<double>());
  require_problem("/v1/fits/{id}/evaluate", "POST",
                  client->Post((path + "?read=instrument").c_str(), R"({"directions": [[30, 0, 30, 180]]})",
                               "application/json"),
                  400);

  require_problem("/v1/fits/{id}/evaluate", "POST", client->Post(path.c_str(), "a,b\n1,2\n", "text/csv"), 400);
  require_problem("/v1/fits/{id}/evaluate", "POST", client->Post(path.c_str(), R"({"directions": [[1, 2]]})", "application/json"), 400);
  require_problem("/v1/fits/{id}/evaluate", "POST", client->Post(path.c_str(), "x", "image/png"), 415);
}

TEST_CASE("results: previews and plots, cached byte for byte", "[http]") {
  auto client = make_client(suite_target());
  const std::string base = "/v1/fits/" + shared_fit_id();
  const auto png = client->Get((base + "/preview.png").c_str());
  REQUIRE(png);
  INFO(png->body.substr(0, 300));
  REQUIRE(png->status == 200);
  CHECK(png->get_header_value("Content-Type") == "image/png");
  CHECK(is_png(png->body));
  const auto same = client->Get((base + "/preview.png").c_str());
  REQUIRE(same);
  CHECK(same->body == png->body);
  const auto not_modified = client->Get((base + "/preview.png").c_str(), {{"If-None-Match", png->get_header_value("ETag")}});
  REQUIRE(not_modified);
  CHECK(not_modified->status == 304);

  const auto lit = client->Get((base + "/preview.png?light=40,0&light=60,180,1,0.5,0.5,2&size=64&tangent=30&exposure=1").c_str());
  REQUIRE(lit);
  REQUIRE(lit->status == 200);
  CHECK(is_png(lit->body));
  CHECK(lit->body != png->body);

  const auto exr = client->Get((base + "/preview.exr?size=32").c_str());
  REQUIRE(exr);
  REQUIRE(exr->status == 200);
  CHECK(exr->get_header_value("Content-Type") == "image/x-exr");
  CHECK(exr->body.compare(0, 4, "\x76\x2f\x31\x01") == 0);

  for (const char* source : {"measured", "compare"}) {
    const auto res = client->Get((base + "/preview.png?size=48&source=" + source).c_str());
    REQUIRE(res);
    INFO(source << ": " << res->body.substr(0, 300));
    CHECK(res->status == 200);
    CHECK(is_png(res->body));
  }
  for (const char* plot : {"distribution", "slices"}) {
    const auto res = client->Get((base + "/plots/" + plot + ".png?size=128").c_str());
    REQUIRE(res);
    INFO(plot << ": " << res->body.substr(0, 300));
    CHECK(res->status == 200);
    CHECK(is_png(res->body));
  }
  require_problem("/v1/fits/{id}/preview.png", "GET", client->Get((base + "/preview.png?size=100000").c_str()), 400);
  require_problem("/v1/fits/{id}/preview.png", "GET", client->Get((base + "/preview.png?light=abc").c_str()), 400);
  require_problem("/v1/fits/{id}/preview.png", "GET", client->Get((base + "/preview.png?source=painted").c_str()), 400);
  std::string many = base + "/preview.png?size=16";
  for (int i = 0; i < 40; ++i) many += "&light=10,0";
  require_problem("/v1/fits/{id}/preview.png", "GET", client->Get(many.c_str()), 400);
  require_problem("/v1/fits/{id}/preview.exr", "GET", client->Get((base + "/preview.exr?exposure=2").c_str()), 400);
}

TEST_CASE("results: identical uncached previews asked at once are rendered once for all", "[http]") {
  auto client = make_client(suite_target());
  const auto shared_count = [&client] {
    const auto metrics = client->Get("/metrics");
    REQUIRE(metrics);
    REQUIRE(metrics->status == 200);
    const std::string name = "\nbrdfmap_renders_shared_total ";
    const std::size_t at = metrics->body.find(name);
    REQUIRE(at != std::string::npos);
    return std::stod(metrics->body.substr(at + name.size()));
  };
  // A light no other test asks for: every request misses the cache; 1024 px renders long
  // enough that the eight arrive while the first is being made.
  const std::string path = "/v1/fits/" + shared_fit_id() + "/preview.png?size=1024&light=33,77";
  const double before = shared_count();
  constexpr int kClients = 8;
  std::vector<std::unique_ptr<httplib::Client>> clients;
  for (int i = 0; i < kClients; ++i) clients.push_back(make_client(suite_target()));
  std::vector<int> status(kClients, 0);
  std::vector<std::string> bodies(kClients), tags(kClients);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kClients; ++i) {
    threads.emplace_back([&, i] {
      ++ready;
      while (ready < kClients) std::this_thread::yield();
      const auto res = clients[static_cast<std::size_t>(i)]->Get(path.c_str());
      if (!res) return;
      status[static_cast<std::size_t>(i)] = res->status;
      bodies[static_cast<std::size_t>(i)] = res->body;
      tags[static_cast<std::size_t>(i)] = res->get_header_value("ETag");
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kClients; ++i) {
    INFO("client " << i << ": " << bodies[static_cast<std::size_t>(i)].substr(0, 300));
    REQUIRE(status[static_cast<std::size_t>(i)] == 200);
    CHECK(is_png(bodies[static_cast<std::size_t>(i)]));
    CHECK(bodies[static_cast<std::size_t>(i)] == bodies[0]);
    CHECK(tags[static_cast<std::size_t>(i)] == tags[0]);
  }
  // Some of the eight were answered with another's render (before: each rendered its own).
  const double shared = shared_count() - before;
  CHECK(shared >= 1);
  CHECK(shared <= kClients - 1);
}

TEST_CASE("results: measured previews fill dropout holes when asked (measured_interp)", "[http]") {
  auto client = make_client(suite_target());
  // The synthetic grid with every seventh data row dropped: the measured preview has holes.
  std::istringstream lines(synthetic_csv(0));
  std::string line, holed;
  int data_rows = 0;
  while (std::getline(lines, line)) {
    const bool data = !line.empty() && line[0] != '#' && line.rfind("theta_i", 0) != 0;
    if (data && ++data_rows % 7 == 3) continue;
    holed += line + "\n";
  }
  const auto posted = post_table(*client, holed);
  REQUIRE(posted);
  REQUIRE(posted->status == 202);
  const std::string id = json::parse(posted->body).at("id");
  REQUIRE(wait_finished(*client, id).at("status") == "succeeded");
  const std::string base = "/v1/fits/" + id + "/preview.png?size=48&source=measured";
  const auto strict = client->Get(base.c_str());
  const auto strict_named = client->Get((base + "&measured_interp=strict").c_str());
  const auto filled = client->Get((base + "&measured_interp=renormalize").c_str());
  const auto nearest = client->Get((base + "&measured_interp=nearest").c_str());
  for (const auto* res : {&strict, &strict_named, &filled, &nearest}) {
    REQUIRE(*res);
    INFO((*res)->body.substr(0, 300));
    REQUIRE((*res)->status == 200);
    require_conforms("/v1/fits/{id}/preview.png", "GET", *res);
  }
  CHECK(strict_named->body == strict->body);  // strict is the default
  CHECK(filled->body != strict->body);        // the holes are filled
  CHECK(nearest->body != strict->body);
  const auto exr = client->Get(("/v1/fits/" + id +
                                "/preview.exr?size=32&source=measured&measured_interp=nearest")
                                   .c_str());
  REQUIRE(exr);
  CHECK(exr->status == 200);
  require_problem("/v1/fits/{id}/preview.png", "GET",
                  client->Get((base + "&measured_interp=smooth").c_str()), 400);
  require_problem("/v1/fits/{id}/preview.png", "GET",
                  client->Get(("/v1/fits/" + id + "/preview.png?measured_interp=nearest").c_str()),
                  400);
  // Between the upload's incidences: linear (the default) or along the mirror direction.
  const auto linear = client->Get((base + "&incidence_interp=linear").c_str());
  const auto mirror = client->Get((base + "&incidence_interp=mirror&measured_interp=renormalize").c_str());
  REQUIRE(linear);
  REQUIRE(mirror);
  REQUIRE(linear->status == 200);
  REQUIRE(mirror->status == 200);
  require_conforms("/v1/fits/{id}/preview.png", "GET", mirror);
  CHECK(linear->body == strict->body);
  CHECK(mirror->body != filled->body);
  require_problem("/v1/fits/{id}/preview.png", "GET",
                  client->Get((base + "&incidence_interp=cubic").c_str()), 400);
  require_problem("/v1/fits/{id}/preview.png", "GET",
                  client->Get(("/v1/fits/" + id + "/preview.png?incidence_interp=mirror").c_str()), 400);
}

namespace {

/// Linear interpolation in a sampled row: values at lo + (hi - lo) j / (n - 1).
double sampled(const json& values, double lo, double hi, double x) {
  const int n = static_cast<int>(values.size());
  const double f = (x - lo) / (hi - lo) * (n - 1);
  if (f < 0.0 || f > n - 1) return 0.0;
  const int j = std::min(static_cast<int>(f), n - 2);
  return values[j].get<double>() * (j + 1 - f) + values[j + 1].get<double>() * (f - j);
}

/// g(k) of one lobe of the model document: bilinear on the documented nodes.
double model_g(const json& shadowing, double kx, double ky, double kz) {
  const int nt = shadowing.at("theta_nodes"), np = shadowing.at("phi_nodes");
  const json& v = shadowing.at("values");
  const double half_pi = std::acos(0.0);
  const double theta = std::clamp(std::atan2(std::hypot(kx, ky), kz), 0.0, half_pi);
  const double ti = (1.0 - std::sqrt(1.0 - theta / half_pi)) * (nt - 1);
  const int i0 = std::min(static_cast<int>(ti), nt - 2);
  auto node = [&](int i) { const double x = 1.0 - double(i) / (nt - 1); return half_pi * (1 - x * x); };
  const double wt = std::clamp((theta - node(i0)) / (node(i0 + 1) - node(i0)), 0.0, 1.0);
  double phi = std::atan2(ky, kx);
  if (phi < 0) phi += 4 * half_pi;
  const double pj = phi / (4 * half_pi / np);
  const int j0 = static_cast<int>(pj) % np, j1 = (j0 + 1) % np;
  const double wp = pj - std::floor(pj);
  auto at = [&](int i, int j) { return v[i * np + j].get<double>(); };
  const double a = at(i0, j0) * (1 - wp) + at(i0, j1) * wp;
  const double b = at(i0 + 1, j0) * (1 - wp) + at(i0 + 1, j1) * wp;
  return std::max(a * (1 - wt) + b * wt, shadowing.at("floor").get<double>());
}

/// f_r of an elliptical-profile model document at (k1, k2) given in degrees.
std::array<double, 3> model_brdf(const json& model, const std::array<double, 4>& d) {
  const double rad = std::acos(-1.0) / 180.0;
  auto dir = [&](double t, double p) {
    return std::array<double, 3>{std::sin(t * rad) * std::cos(p * rad), std::sin(t * rad) * std::sin(p * rad),
                                 std::cos(t * rad)};
  };
  const auto k1 = dir(d[0], d[1]), k2 = dir(d[2], d[3]);
  std::array<double, 3> h{k1[0] + k2[0], k1[1] + k2[1], k1[2] + k2[2]};
  const double len = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
  for (double& c : h) c /= len;
  const double m = 1.0 - (k1[0] * h[0] + k1[1] * h[1] + k1[2] * h[2]);
  const json& lobe = model.at("lobes").at(0);
  REQUIRE(lobe.at("density").at("kind") == "profile");
  const double phi0 = lobe.at("phi0"), ax = lobe.at("alpha_x"), ay = lobe.at("alpha_y");
  const double x = (h[0] * std::cos(phi0) + h[1] * std::sin(phi0)) / h[2] / ax;
  const double y = (h[1] * std::cos(phi0) - h[0] * std::sin(phi0)) / h[2] / ay;
  const double root = std::sqrt(1.0 + x * x + y * y);
  const double zeta = std::sqrt(1.0 - 1.0 / root);
  const double u = sampled(lobe.at("density").at("values"), 0.0, 1.0, zeta);
  const double p = lobe.at("rho_s").get<double>() * u /
                   (std::acos(-1.0) * ax * ay * root * root * root * std::pow(h[2], 4));
  const double factor = p * lobe.at("mean_cosine").get<double>() /
                        (4 * model_g(lobe.at("shadowing"), k1[0], k1[1], k1[2]) *
                         model_g(lobe.at("shadowing"), k2[0], k2[1], k2[2]));
  std::array<double, 3> f{};
  for (int c = 0; c < 3; ++c) {
    f[c] = model.at("rho_d")[c].get<double>() / std::acos(-1.0) +
           factor * (model.at("fresnel_r0")[c].get<double>() + model.at("fresnel_rise")[c].get<double>() * std::pow(m, 5));
  }
  return f;
}

}  // namespace

TEST_CASE("results: the viewer's model document reproduces evaluate, and GET / is the page", "[http]") {
  auto client = make_client(suite_target());
  const std::string base = "/v1/fits/" + shared_fit_id();
  const auto res = client->Get((base + "/model").c_str());
  REQUIRE(res);
  INFO(res->body.substr(0, 300));
  REQUIRE(res->status == 200);
  require_conforms("/v1/fits/{id}/model", "GET", res);
  const json model = json::parse(res->body);
  CHECK(model.at("schema") == "brdfmap.viewer-model/1");
  const json& lobe = model.at("lobes").at(0);
  CHECK(lobe.at("shadowing").at("values").size() == 46u * 48u);
  const std::vector<std::array<double, 4>> directions = {
      {30, 0, 30, 180}, {45, 90, 20, 270}, {10, 0, 70, 200}, {60, 30, 60, 210}, {0, 0, 0, 0}, {80, 120, 5, 300}};
  json body = {{"directions", json::array()}};
  for (const auto& d : directions) body["directions"].push_back({d[0], d[1], d[2], d[3]});
  const auto evaluated = client->Post((base + "/evaluate").c_str(), body.dump(), "application/json");
  REQUIRE(evaluated);
  REQUIRE(evaluated->status == 200);
  const json values = json::parse(evaluated->body).at("values");
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const auto f = model_brdf(model, directions[i]);
    for (int c = 0; c < 3; ++c) {
      const double expected = values[i][c].get<double>();
      INFO("direction " << i << " channel " << c << ": model " << f[c] << ", evaluate " << expected);
      CHECK(std::fabs(f[c] - expected) <= 1e-3 * expected + 1e-9);
    }
  }
  require_problem("/v1/fits/{id}/model", "GET", client->Get((base + "/model?x=1").c_str()), 400);
  require_problem("/v1/fits/{id}/model", "GET", client->Get("/v1/fits/0123456789abcdef/model"), 404);

  const auto page = client->Get("/");
  REQUIRE(page);
  REQUIRE(page->status == 200);
  CHECK(page->get_header_value("Content-Type") == "text/html; charset=utf-8");
  CHECK(page->get_header_value("Content-Security-Policy").find("default-src 'none'") != std::string::npos);
  CHECK(page->body.rfind("<!doctype html>", 0) == 0);
  CHECK(page->body.find("/v1/fits/") != std::string::npos);
  CHECK(page->body.find("<!-- inline:") == std::string::npos);
  require_problem("/", "GET", client->Get("/?x=1"), 400);
}

TEST_CASE("results: exports for renderers, MERL and albedo", "[http]") {
  auto client = make_client(suite_target());
  const std::string base = "/v1/fits/" + shared_fit_id() + "/export";
  const auto mitsuba = client->Get((base + "?to=mitsuba").c_str());
  REQUIRE(mitsuba);
  REQUIRE(mitsuba->status == 200);
  require_conforms("/v1/fits/{id}/export", "GET", mitsuba);
  CHECK(mitsuba->get_header_value("Content-Type") == "application/xml");
  CHECK(mitsuba->body.find("<bsdf type=") != std::string::npos);
  CHECK(mitsuba->body.find("relRMS") != std::string::npos);
  CHECK(mitsuba->get_header_value("X-Export-Notes").find("relRMS") != std::string::npos);
  // Cached: the same bytes and notes again.
  const auto again = client->Get((base + "?to=mitsuba").c_str());
  REQUIRE(again);
  CHECK(again->body == mitsuba->body);
  CHECK(again->get_header_value("X-Export-Notes") == mitsuba->get_header_value("X-Export-Notes"));
  const auto pbrt = client->Get((base + "?to=pbrt").c_str());
  REQUIRE(pbrt);
  CHECK(pbrt->body.find("MakeNamedMaterial") != std::string::npos);
  const auto albedo = client->Get((base + "?to=albedo").c_str());
  REQUIRE(albedo);
  CHECK(albedo->get_header_value("Content-Type") == "text/csv");
  CHECK(albedo->body.find("theta_i_deg,E_r,E_g,E_b") != std::string::npos);
  const auto merl = client->Get((base + "?to=merl").c_str());
  REQUIRE(merl);
  REQUIRE(merl->status == 200);
  CHECK(merl->body.size() == 34992012u);
  const auto shader = client->Get((base + "?to=brdf-explorer").c_str());
  REQUIRE(shader);
  REQUIRE(shader->status == 200);
  require_conforms("/v1/fits/{id}/export", "GET", shader);
  CHECK(shader->get_header_value("Content-Type") == "text/plain");
  CHECK(shader->body.rfind("analytic\n", 0) == 0);
  CHECK(shader->body.find("vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)") != std::string::npos);
  CHECK(shader->get_header_value("Content-Disposition").find(".brdf\"") != std::string::npos);
  const auto rgl = client->Get((base + "?to=rgl").c_str());
  REQUIRE(rgl);
  REQUIRE(rgl->status == 200);
  require_conforms("/v1/fits/{id}/export", "GET", rgl);
  CHECK(rgl->get_header_value("Content-Type") == "application/octet-stream");
  CHECK(rgl->get_header_value("Content-Disposition").find(".bsdf\"") != std::string::npos);
  CHECK(rgl->get_header_value("X-Export-Notes").find("RGL tensor file") != std::string::npos);
  // The body is an RGL file the reader takes (its fields as the renderers check them).
  const brdfmap::RglMaterial material = brdfmap::parse_rgl_material(rgl->body, "<export>");
  CHECK(material.description.find(shared_fit_id()) != std::string::npos);
  const auto spectral = client->Get((base + "?to=rgl-spectral").c_str());
  REQUIRE(spectral);
  REQUIRE(spectral->status == 200);
  require_conforms("/v1/fits/{id}/export", "GET", spectral);
  CHECK_FALSE(brdfmap::parse_rgl_material(spectral->body, "<export>").wavelengths.empty());
  require_problem("/v1/fits/{id}/export", "GET", client->Get(base.c_str()), 400);
  require_problem("/v1/fits/{id}/export", "GET", client->Get((base + "?to=blender").c_str()), 400);
  require_problem("/v1/fits/{id}/export", "GET", client->Get((base + "?to=pbrt&size=3").c_str()), 400);
}

namespace {

/// Exit code of `brdfmap ARGUMENTS` (the CLI of this build), its output discarded.
int run_cli(const std::string& arguments) {
  const std::string command =
      std::string(BRDFMAP_BINARY_DIR) + "/server/cli/brdfmap " + arguments + " >/dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::size_t csv_data_rows(const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  std::size_t rows = 0;
  bool header = false;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    ++rows;
  }
  return rows;
}

}  // namespace

TEST_CASE("drift: the CLI and the API share defaults, format names and number rules", "[http]") {
  auto client = make_client(suite_target());
  const std::string id = shared_fit_id();
  const std::string base = "/v1/fits/" + id;

  // A light without R,G,B has radiance pi in both front ends (json/front_end_defaults.h).
  const auto plain = client->Get((base + "/preview.exr?size=32").c_str());
  const auto pi = client->Get(
      (base + "/preview.exr?size=32&light=0,0,3.141592653589793,3.141592653589793,3.141592653589793")
          .c_str());
  REQUIRE(plain);
  REQUIRE(pi);
  REQUIRE(plain->status == 200);
  REQUIRE(pi->status == 200);
  CHECK(plain->body == pi->body);

  // `brdfmap table` and GET .../table sample the same default grid.
  const json job = json::parse(client->Get(base.c_str())->body);
  const auto dir = std::filesystem::temp_directory_path() / ("brdfmap_drift_" + id);
  std::filesystem::create_directories(dir);
  const std::string fit_path = (dir / "fit.json").string();
  const std::string cli_table = (dir / "cli.csv").string();
  { std::ofstream(fit_path) << job.at("result").dump(); }
  REQUIRE(run_cli("table " + fit_path + " " + cli_table) == 0);
  std::ifstream in(cli_table);
  const std::string cli_text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const auto api_table = client->Get((base + "/table").c_str());
  REQUIRE(api_table);
  REQUIRE(api_table->status == 200);
  CHECK(csv_data_rows(cli_text) == csv_data_rows(api_table->body));

  // The format aliases parse_table_format accepts (bin = utia) are accepted by uploads too.
  const auto utia = client->Get((base + "/table?format=utia").c_str());
  REQUIRE(utia);
  REQUIRE(utia->status == 200);
  const auto aliased = post_table(*client, utia->body, std::string(kFastFit) + "&format=bin",
                                  "application/octet-stream");
  REQUIRE(aliased);
  INFO(aliased->body);
  REQUIRE(aliased->status == 202);
  const std::string aliased_id = json::parse(aliased->body).at("id");
  CHECK(json::parse(aliased->body).at("source").at("format") == "utia");
  client->Delete(("/v1/fits/" + aliased_id).c_str());

  // An integer option written as "16.0" is refused everywhere: query, fit option and CLI flag.
  require_problem("/v1/fits/{id}/preview.png", "GET",
                  client->Get((base + "/preview.png?size=16.0").c_str()), 400);
  require_problem("/v1/fits", "POST", post_table(*client, synthetic_csv(0), "M=16.0"), 400);
  CHECK(run_cli("render " + fit_path + " --size 16.0 -o " + (dir / "r.png").string()) == 2);
  CHECK(run_cli("render " + fit_path + " --size 16 -o " + (dir / "r.png").string()) == 0);
  std::filesystem::remove_all(dir);
}
