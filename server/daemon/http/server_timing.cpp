#include "daemon/http/server_timing.h"

#include <cstdio>

namespace brdfmap::service::server_timing {
namespace {

struct Counters {
  std::chrono::steady_clock::duration database{0};
  bool used_database = false;
};
thread_local Counters t_counters;

double milliseconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace

void begin() { t_counters = Counters{}; }

void add_database(std::chrono::steady_clock::duration waited) {
  t_counters.database += waited;
  t_counters.used_database = true;
}

std::string header_value(std::chrono::steady_clock::duration handler) {
  char text[96];
  if (t_counters.used_database) {
    std::snprintf(text, sizeof text, "app;dur=%.3f, db;dur=%.3f", milliseconds(handler),
                  milliseconds(t_counters.database));
  } else {
    std::snprintf(text, sizeof text, "app;dur=%.3f", milliseconds(handler));
  }
  return text;
}

}  // namespace brdfmap::service::server_timing
