// The dashboard's static files (client/web/ and the vendored Leaflet), embedded in the binary at
// build time by client/web/embed_assets.py into a generated web_assets.cc.
//
// Contract: kWebAssets lists every file once by its URL path ("/index.html", "/app.js",
// "/vendor/leaflet/leaflet.js", ...), with its MIME type, its bytes, the same bytes gzipped
// (deterministic: no name, no time stamp; null when gzip does not make it smaller) and a strong
// ETag (quoted, from SHA-256 of the bytes) that changes exactly when the bytes do.
#ifndef HITCHHIKE_SERVER_TRANSPORT_DAEMON_WEB_ASSETS_H_
#define HITCHHIKE_SERVER_TRANSPORT_DAEMON_WEB_ASSETS_H_

#include <cstddef>

namespace hh::daemon {

struct WebAsset {
  const char* path = nullptr;
  const char* content_type = nullptr;
  const unsigned char* data = nullptr;
  size_t size = 0;
  const unsigned char* gzip = nullptr;  // null: serve `data` to everyone
  size_t gzip_size = 0;
  const char* etag = nullptr;
};

extern const WebAsset kWebAssets[];
extern const size_t kNumWebAssets;

}  // namespace hh::daemon

#endif  // HITCHHIKE_SERVER_TRANSPORT_DAEMON_WEB_ASSETS_H_
