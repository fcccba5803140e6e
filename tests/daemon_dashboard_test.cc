// The dashboard's static answers (server/transport/daemon/dashboard.h) and the embedded files
// (web_assets.h): headers, conditional GETs, gzip negotiation, the CSP, tile origins, and the
// page weight budget (the 500 kB gzipped), which is deterministic.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

#include "server/transport/daemon/dashboard.h"
#include "server/transport/daemon/web_assets.h"

namespace hh::daemon {
namespace {

const unsigned char kRaw[] = {'h', 'e', 'l', 'l', 'o'};
const unsigned char kGz[] = {0x1f, 0x8b, 1, 2};
const WebAsset kAsset{.path = "/x.js",
                      .content_type = "text/javascript; charset=utf-8",
                      .data = kRaw,
                      .size = sizeof kRaw,
                      .gzip = kGz,
                      .gzip_size = sizeof kGz,
                      .etag = "\"abc\""};

std::string H(const rest::RestResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return v;
  }
  return "<none>";
}

rest::RestRequest Get(std::vector<std::pair<std::string, std::string>> headers = {}) {
  rest::RestRequest r;
  r.method = "GET";
  r.path = "/x.js";
  r.headers = std::move(headers);
  return r;
}

TEST(DashboardTest, ServesRawBytesWithValidatorsAndSecurityHeaders) {
  rest::RestResponse r = ServeAsset(kAsset, Get(), "");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "hello");
  EXPECT_EQ(r.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(H(r, "ETag"), "\"abc\"");
  EXPECT_EQ(H(r, "Cache-Control"), "no-cache");
  EXPECT_EQ(H(r, "Vary"), "Accept-Encoding");
  EXPECT_EQ(H(r, "Content-Encoding"), "<none>");
  EXPECT_EQ(H(r, "X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(H(r, "Referrer-Policy"), "no-referrer");
  EXPECT_EQ(H(r, "X-Frame-Options"), "DENY");
  const std::string csp = H(r, "Content-Security-Policy");
  EXPECT_NE(csp.find("default-src 'none'"), std::string::npos) << csp;
  EXPECT_NE(csp.find("script-src 'self';"), std::string::npos) << csp;
  EXPECT_NE(csp.find("style-src 'self';"), std::string::npos) << csp;
  EXPECT_NE(csp.find("connect-src 'self';"), std::string::npos) << csp;
  EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << csp;
  EXPECT_EQ(csp.find("unsafe"), std::string::npos) << csp;
}

TEST(DashboardTest, GzipOnlyWhenAccepted) {
  EXPECT_EQ(ServeAsset(kAsset, Get({{"accept-encoding", "gzip, deflate, br"}}), "").body,
            std::string(reinterpret_cast<const char*>(kGz), sizeof kGz));
  rest::RestResponse gz = ServeAsset(kAsset, Get({{"accept-encoding", "br;q=1, GZIP;q=0.5"}}), "");
  EXPECT_EQ(H(gz, "Content-Encoding"), "gzip");
  EXPECT_EQ(gz.body.size(), sizeof kGz);
  EXPECT_EQ(ServeAsset(kAsset, Get({{"accept-encoding", "*"}}), "").body.size(), sizeof kGz);
  // Refused with q=0, or not offered: the raw bytes.
  EXPECT_EQ(ServeAsset(kAsset, Get({{"accept-encoding", "gzip;q=0"}}), "").body, "hello");
  EXPECT_EQ(ServeAsset(kAsset, Get({{"accept-encoding", "br, deflate"}}), "").body, "hello");
  EXPECT_EQ(ServeAsset(kAsset, Get({{"accept-encoding", "gzipx"}}), "").body, "hello");
  WebAsset png = kAsset;
  png.gzip = nullptr;
  png.gzip_size = 0;
  rest::RestResponse raw = ServeAsset(png, Get({{"accept-encoding", "gzip"}}), "");
  EXPECT_EQ(raw.body, "hello");
  EXPECT_EQ(H(raw, "Content-Encoding"), "<none>");
}

TEST(DashboardTest, IfNoneMatchGives304WithoutBody) {
  for (const char* inm : {"\"abc\"", "W/\"abc\"", "\"zzz\", \"abc\"", "*"}) {
    rest::RestResponse r = ServeAsset(kAsset, Get({{"if-none-match", inm}}), "");
    EXPECT_EQ(r.status, 304) << inm;
    EXPECT_TRUE(r.body.empty()) << inm;
    EXPECT_EQ(H(r, "ETag"), "\"abc\"") << inm;
  }
  EXPECT_EQ(ServeAsset(kAsset, Get({{"if-none-match", "\"abd\""}}), "").status, 200);
  EXPECT_EQ(ServeAsset(kAsset, Get({{"if-none-match", "abc"}}), "").status, 200);
}

TEST(DashboardTest, TileOriginOnlyForHttpUrlsAndIntoTheImagePolicy) {
  auto o = TileOrigin("https://tiles.example.org:8443/osm/{z}/{x}/{y}.png");
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(*o, "https://tiles.example.org:8443");
  EXPECT_EQ(*TileOrigin("http://10.0.0.2/{z}/{x}/{y}.png"), "http://10.0.0.2");
  for (const char* bad : {"javascript:alert(1)", "ftp://x/{z}", "https://", "https://a b/{z}",
                          "https://x'; script-src *;/{z}", "https://host-only"}) {
    EXPECT_EQ(TileOrigin(bad).status().code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  rest::RestResponse r = ServeAsset(kAsset, Get(), "https://tiles.example.org");
  EXPECT_NE(H(r, "Content-Security-Policy").find("img-src 'self' data: https://tiles.example.org;"),
            std::string::npos);
}

const WebAsset* Find(const std::string& path) {
  for (size_t i = 0; i < kNumWebAssets; ++i) {
    if (path == kWebAssets[i].path) return &kWebAssets[i];
  }
  return nullptr;
}

TEST(DashboardTest, TheEmbeddedPageIsCompleteAndWithinItsWeightBudget) {
  for (const char* p :
       {"/index.html", "/style.css", "/js/app.js", "/js/api.js", "/js/format.js", "/js/core.js",
        "/js/fleet.js", "/js/mission.js", "/js/currents.js", "/js/whatif.js",
        "/vendor/leaflet/leaflet.min.js", "/vendor/leaflet/leaflet.css"}) {
    EXPECT_NE(Find(p), nullptr) << p;
  }
  ASSERT_NE(Find("/index.html"), nullptr);
  EXPECT_EQ(std::string(Find("/index.html")->content_type), "text/html; charset=utf-8");
  EXPECT_EQ(std::string(Find("/js/app.js")->content_type), "text/javascript; charset=utf-8");
  size_t gz_total = 0;
  std::set<std::string> etags;
  for (size_t i = 0; i < kNumWebAssets; ++i) {
    const WebAsset& a = kWebAssets[i];
    if (a.gzip != nullptr) {
      EXPECT_LT(a.gzip_size, a.size) << a.path;
      EXPECT_EQ(a.gzip[0], 0x1f) << a.path;  // gzip magic
      EXPECT_EQ(a.gzip[1], 0x8b) << a.path;
    }
    gz_total += a.gzip != nullptr ? a.gzip_size : a.size;
    etags.insert(a.etag);
  }
  EXPECT_EQ(etags.size(), kNumWebAssets);  // distinct files, distinct validators
  EXPECT_LE(gz_total, 500u * 1024) << "every embedded file, gzipped";
  // No inline scripts or styles in the page (the CSP would block them anyway).
  const std::string html(reinterpret_cast<const char*>(Find("/index.html")->data),
                         Find("/index.html")->size);
  EXPECT_FALSE(std::regex_search(html, std::regex("<script(?![^>]*\\bsrc=)[^>]*>")));
  EXPECT_EQ(html.find("style="), std::string::npos);
  EXPECT_EQ(html.find("<style"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex("\\son[a-z]+=")));  // no event attributes
}

}  // namespace
}  // namespace hh::daemon
