// The dashboard's static files as REST answers (dashboard.h).
#include "server/transport/daemon/dashboard.h"

#include <algorithm>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/transport/rest/gzip_body.h"

namespace hh::daemon {
namespace {

const std::string* Header(const rest::RestRequest& r, absl::string_view name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return &v;
  }
  return nullptr;
}

bool EtagListed(absl::string_view inm, absl::string_view etag) {
  if (absl::StripAsciiWhitespace(inm) == "*") return true;
  for (absl::string_view one : absl::StrSplit(inm, ',')) {
    one = absl::StripPrefix(absl::StripAsciiWhitespace(one), "W/");
    if (one == etag) return true;
  }
  return false;
}

}  // namespace

absl::StatusOr<std::string> TileOrigin(const std::string& tile_url) {
  absl::string_view rest = tile_url;
  std::string scheme;
  if (absl::ConsumePrefix(&rest, "https://")) {
    scheme = "https://";
  } else if (absl::ConsumePrefix(&rest, "http://")) {
    scheme = "http://";
  } else {
    return absl::InvalidArgumentError(absl::StrCat(
        "--dashboard-tile-url must start with http:// or https://, got \"", tile_url, "\""));
  }
  const absl::string_view host = rest.substr(0, rest.find('/'));
  const bool clean = !host.empty() && std::all_of(host.begin(), host.end(), [](char c) {
    return absl::ascii_isalnum(c) || c == '.' || c == '-' || c == ':' || c == '[' || c == ']';
  });
  if (!clean || rest.find('/') == absl::string_view::npos) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--dashboard-tile-url needs a host and a path such as /{z}/{x}/{y}.png, got \"", tile_url,
        "\""));
  }
  return absl::StrCat(scheme, host);
}

std::vector<std::pair<std::string, std::string>> SecurityHeaders(const std::string& tile_origin) {
  const std::string img = tile_origin.empty() ? "'self' data:" : "'self' data: " + tile_origin;
  return {{"Content-Security-Policy",
           absl::StrCat("default-src 'none'; script-src 'self'; style-src 'self'; img-src ", img,
                        "; connect-src 'self'; font-src 'self'; manifest-src 'self'; "
                        "base-uri 'none'; form-action 'none'; frame-ancestors 'none'; "
                        "object-src 'none'")},
          {"X-Content-Type-Options", "nosniff"},
          {"Referrer-Policy", "no-referrer"},
          {"X-Frame-Options", "DENY"}};
}

rest::RestResponse ServeAsset(const WebAsset& asset, const rest::RestRequest& request,
                              const std::string& tile_origin) {
  rest::RestResponse out;
  out.content_type = asset.content_type;
  out.headers = SecurityHeaders(tile_origin);
  out.headers.emplace_back("ETag", asset.etag);
  out.headers.emplace_back("Cache-Control", "no-cache");
  out.headers.emplace_back("Vary", "Accept-Encoding");
  if (const std::string* inm = Header(request, "if-none-match");
      inm != nullptr && EtagListed(*inm, asset.etag)) {
    out.status = 304;
    return out;
  }
  if (asset.gzip != nullptr && rest::AcceptsGzip(request)) {
    out.headers.emplace_back("Content-Encoding", "gzip");
    out.body.assign(reinterpret_cast<const char*>(asset.gzip), asset.gzip_size);
  } else {
    out.body.assign(reinterpret_cast<const char*>(asset.data), asset.size);
  }
  return out;
}

absl::Status AddDashboard(rest::HttpServer* http, const DashboardOptions& options) {
  std::string origin;
  if (!options.tile_url.empty()) {
    auto o = TileOrigin(options.tile_url);
    if (!o.ok()) return o.status();
    origin = *o;
  }
  for (size_t i = 0; i < kNumWebAssets; ++i) {
    const WebAsset* a = &kWebAssets[i];
    auto handler = [a, origin](const rest::RestRequest& r) { return ServeAsset(*a, r, origin); };
    // A memory copy: answered on the event loop, never waiting for a worker.
    http->AddRawHandler("GET", a->path, handler, rest::RawHandlerMode::kOnLoop);
    if (std::string(a->path) == "/index.html") {
      http->AddRawHandler("GET", "/", handler, rest::RawHandlerMode::kOnLoop);
    }
  }
  google::protobuf::Struct config;
  (*config.mutable_fields())["tile_url"].set_string_value(options.tile_url);
  (*config.mutable_fields())["api_prefix"].set_string_value("/v1");
  std::string body;
  if (!google::protobuf::util::MessageToJsonString(config, &body).ok()) {
    return absl::InternalError("cannot render the dashboard's config.json");
  }
  http->AddRawHandler(
      "GET", "/config.json",
      [body, origin](const rest::RestRequest&) {
        rest::RestResponse r;
        r.body = body;
        r.headers = SecurityHeaders(origin);
        r.headers.emplace_back("Cache-Control", "no-cache");
        return r;
      },
      rest::RawHandlerMode::kOnLoop);
  return absl::OkStatus();
}

}  // namespace hh::daemon
