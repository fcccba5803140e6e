// The operator dashboard's static files (web_assets.h) as REST answers: hitchhiked serves them
// at / on its REST port (plain or TLS), beside the API.
//
// Contract:
// - ServeAsset answers GET (and HEAD) of one asset: its MIME type, its strong ETag (If-None-Match
//   matching it: 304, no body), the gzipped bytes with Content-Encoding: gzip when the request's
//   Accept-Encoding allows gzip (Vary: Accept-Encoding always), Cache-Control: no-cache (the
//   browser keeps a copy and revalidates it, so a new build is seen at once), and the security
//   headers of SecurityHeaders.
// - SecurityHeaders: a Content-Security-Policy without 'unsafe-inline' or 'unsafe-eval' (scripts,
//   styles, fonts and connections from the page's own origin only; images also from data: URLs
//   and from the tile server's origin when a tile URL is configured; no framing, no plugins, no
//   <base>), X-Content-Type-Options: nosniff, Referrer-Policy: no-referrer, X-Frame-Options:
//   DENY.
// - AddDashboard registers every asset under its path, "/" as /index.html, and /config.json
//   ({"tile_url": ..., "api_prefix": "/v1"}) for the page's settings. A tile URL that is not
//   http(s)://host/... is INVALID_ARGUMENT.
#ifndef HITCHHIKE_SERVER_TRANSPORT_DAEMON_DASHBOARD_H_
#define HITCHHIKE_SERVER_TRANSPORT_DAEMON_DASHBOARD_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/transport/daemon/web_assets.h"
#include "server/transport/rest/http_server.h"

namespace hh::daemon {

struct DashboardOptions {
  // Base-map tiles ("https://tiles.example.org/{z}/{x}/{y}.png"); empty: none (land from the
  // forecast only).
  std::string tile_url;
};

// The origin ("https://tiles.example.org") of a tile URL; INVALID_ARGUMENT if it is not http(s).
absl::StatusOr<std::string> TileOrigin(const std::string& tile_url);

std::vector<std::pair<std::string, std::string>> SecurityHeaders(const std::string& tile_origin);

rest::RestResponse ServeAsset(const WebAsset& asset, const rest::RestRequest& request,
                              const std::string& tile_origin);

absl::Status AddDashboard(rest::HttpServer* http, const DashboardOptions& options);

}  // namespace hh::daemon

#endif  // HITCHHIKE_SERVER_TRANSPORT_DAEMON_DASHBOARD_H_
