// GET /: the web viewer, one self-contained HTML page (its CSS and JavaScript inlined from
// server/daemon/web/ at build time, web/embed_page.cmake), so the daemon needs no files and
// the page no network access beyond this service.
#include "daemon/service.h"

#include "daemon/http/http_params.h"
#include "daemon/viewer_page.h"

namespace brdfmap::service {

void Service::handle_viewer(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  // Why these headers: the page may only talk to this origin and run its own inline code
  // (no CDN, no third-party script), and it never leaks its URL to another site.
  res.set_header("Content-Security-Policy",
                 "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                 "img-src 'self' blob: data:; connect-src 'self'; base-uri 'none'; "
                 "form-action 'none'; frame-ancestors 'none'");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("Cache-Control", "no-cache");
  res.set_content(kViewerPage, kViewerPageSize, "text/html; charset=utf-8");
}

}  // namespace brdfmap::service
