// The dashboard's server side on a real hitchhiked (fixture: server_e2e_fixture.h, the GOFS
// sample and mission m1 off the Washington coast): GET /v1/caller, the land outline and the
// strided current field (shapes, consistency between the two, block means, limits and errors),
// the embedded page at / (headers, gzip, 304, --no-dashboard), conditional GETs on the API, and
// CORS (off by default, --cors-origin).
#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/time_util.h"
#include "hitchhike/v1/map.pb.h"
#include "hitchhike/v1/session.pb.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"

namespace hh::test {
namespace {

namespace v1 = ::hitchhike::v1;
using google::protobuf::util::TimeUtil;

struct Http {
  int status = 0;
  std::string body;
  httplib::Headers headers;
  std::string Header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? "<none>" : it->second;
  }
};

Http Call(int port, const std::string& method, const std::string& path, httplib::Headers h) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(30);
  cli.set_decompress(false);
  httplib::Result r = method == "GET"       ? cli.Get(path, h)
                      : method == "OPTIONS" ? cli.Options(path, h)
                                            : cli.Post(path, h, "", "application/json");
  Http out;
  if (!r) return out;
  out.status = r->status;
  out.body = r->body;
  out.headers = r->headers;
  return out;
}

class MapE2eTest : public ServerE2eTest {
 protected:
  void StartReady(std::vector<std::string> flags = {}) {
    ASSERT_NO_FATAL_FAILURE(StartServer(std::move(flags)));
    ASSERT_NO_FATAL_FAILURE(ImportGofs());
    ASSERT_NO_FATAL_FAILURE(CreateMission());
    ASSERT_EQ(WaitReady().value_state(), v1::Mission::READY);
  }
  Http Get(const std::string& path, httplib::Headers h = {}) {
    h.emplace("authorization", absl::StrCat("Bearer ", acme_));
    return Call(server_->http_port(), "GET", path, h);
  }
};

// True when (lon, lat) lies strictly inside one of the outline's boxes.
bool InsideABox(const google::protobuf::Struct& fc, double lon, double lat) {
  const auto& polys = fc.fields()
                          .at("features")
                          .list_value()
                          .values(0)
                          .struct_value()
                          .fields()
                          .at("geometry")
                          .struct_value()
                          .fields()
                          .at("coordinates")
                          .list_value();
  for (const auto& poly : polys.values()) {
    const auto& ring = poly.list_value().values(0).list_value();
    const double w = ring.values(0).list_value().values(0).number_value();
    const double s = ring.values(0).list_value().values(1).number_value();
    const double e = ring.values(2).list_value().values(0).number_value();
    const double n = ring.values(2).list_value().values(1).number_value();
    if (lon > w && lon < e && lat > s && lat < n) return true;
  }
  return false;
}

TEST_F(MapE2eTest, CallerLandAndCurrents) {
  ASSERT_NO_FATAL_FAILURE(StartReady());
  // Who am I.
  RestResult who = Rest("GET", "/v1/caller", other_);
  ASSERT_EQ(who.status, 200) << who.body;
  v1::CallerInfo ci;
  ASSERT_TRUE(ParseJson(who.body, &ci));
  EXPECT_EQ(ci.operator_(), "operators/other");
  EXPECT_FALSE(ci.admin());
  EXPECT_FALSE(ci.key_id().empty());
  EXPECT_EQ(who.body.find(other_), std::string::npos) << "the key itself is never echoed";
  EXPECT_DOUBLE_EQ(ci.stale_after_s(), 36 * 3600.0);
  EXPECT_EQ(RestCall(server_->http_port(), "GET", "/v1/caller", "", "", false).status, 401);
  EXPECT_EQ(Rest("GET", "/v1/caller", "not-a-key").status, 401);

  // The current field on the solve's own grid (stride 1) and at stride 2.
  RestResult c1r =
      Rest("GET", absl::StrCat(kMission, ":currents?stride=1&max_points=20000"), acme_);
  ASSERT_EQ(c1r.status, 200) << c1r.body;
  v1::CurrentField c1;
  ASSERT_TRUE(ParseJson(c1r.body, &c1));
  const int nx = c1.lon_deg_size(), ny = c1.lat_deg_size();
  ASSERT_GT(nx, 3);
  ASSERT_GT(ny, 3);
  ASSERT_EQ(c1.u_mps_size(), nx * ny);
  ASSERT_EQ(c1.v_mps_size(), nx * ny);
  ASSERT_EQ(c1.land_size(), nx * ny);
  EXPECT_EQ(c1.stride(), 1);
  // Default time: the GOFS sample is in the past, so its first time.
  EXPECT_EQ(c1.time().seconds(), c1.valid_start().seconds());
  EXPECT_LT(c1.valid_start().seconds(), c1.valid_end().seconds());
  EXPECT_EQ(c1.provenance().value_version(), 1);
  int land = 0;
  for (bool l : c1.land()) land += l;
  EXPECT_GT(land, 0) << "the Washington coast is on m1's grid";
  EXPECT_LT(land, nx * ny);

  RestResult c2r =
      Rest("GET", absl::StrCat(kMission, ":currents?stride=2&max_points=20000"), acme_);
  ASSERT_EQ(c2r.status, 200) << c2r.body;
  v1::CurrentField c2;
  ASSERT_TRUE(ParseJson(c2r.body, &c2));
  ASSERT_EQ(c2.lon_deg_size(), (nx + 1) / 2);
  ASSERT_EQ(c2.lat_deg_size(), (ny + 1) / 2);
  // Every stride-2 point is the mean of its block's water nodes at stride 1 (each rounded to
  // 1 mm/s, hence the tolerance), and land exactly when the whole block is.
  for (int cj = 0; cj < c2.lat_deg_size(); ++cj) {
    for (int ci = 0; ci < c2.lon_deg_size(); ++ci) {
      double su = 0, sv = 0;
      int water = 0;
      for (int j = 2 * cj; j < std::min(ny, 2 * cj + 2); ++j) {
        for (int i = 2 * ci; i < std::min(nx, 2 * ci + 2); ++i) {
          if (c1.land(j * nx + i)) continue;
          su += c1.u_mps(j * nx + i);
          sv += c1.v_mps(j * nx + i);
          ++water;
        }
      }
      const int k = cj * c2.lon_deg_size() + ci;
      EXPECT_EQ(c2.land(k), water == 0) << ci << "," << cj;
      if (water > 0) {
        EXPECT_NEAR(c2.u_mps(k), su / water, 1.5e-3) << ci << "," << cj;
        EXPECT_NEAR(c2.v_mps(k), sv / water, 1.5e-3) << ci << "," << cj;
      }
    }
  }
  EXPECT_NEAR(c2.lon_deg(0), 0.5 * (c1.lon_deg(0) + c1.lon_deg(1)), 1e-9);

  // The land outline at full resolution covers exactly the land points of the stride-1 field.
  RestResult lr = Rest("GET", absl::StrCat(kMission, ":land?max_polygons=20000"), acme_);
  ASSERT_EQ(lr.status, 200) << lr.body;
  v1::LandOutline lo;
  ASSERT_TRUE(ParseJson(lr.body, &lo));
  ASSERT_EQ(lo.stride(), 1);
  ASSERT_GT(lo.polygons(), 0);
  ASSERT_EQ(lo.bbox_deg_size(), 4);
  const auto& fc = lo.geojson();
  EXPECT_EQ(fc.fields().at("type").string_value(), "FeatureCollection");
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      EXPECT_EQ(InsideABox(fc, c1.lon_deg(i), c1.lat_deg(j)), c1.land(j * nx + i))
          << c1.lon_deg(i) << "," << c1.lat_deg(j);
    }
  }
  // A tighter budget coarsens the outline.
  RestResult small = Rest("GET", absl::StrCat(kMission, ":land?max_polygons=3"), acme_);
  ASSERT_EQ(small.status, 200) << small.body;
  v1::LandOutline lo3;
  ASSERT_TRUE(ParseJson(small.body, &lo3));
  EXPECT_LE(lo3.polygons(), 3);
  EXPECT_GT(lo3.stride(), 1);

  // Limits and errors.
  ExpectRestError(Rest("GET", absl::StrCat(kMission, ":land?max_polygons=20001"), acme_), 400,
                  "INVALID_ARGUMENT");
  ExpectRestError(Rest("GET", absl::StrCat(kMission, ":currents?max_points=20001"), acme_), 400,
                  "INVALID_ARGUMENT");
  RestResult dense = Rest("GET", absl::StrCat(kMission, ":currents?stride=1&max_points=10"), acme_);
  ExpectRestError(dense, 400, "INVALID_ARGUMENT");
  EXPECT_NE(ErrorMessage(dense.body).find("more than max_points 10"), std::string::npos)
      << dense.body;
  RestResult early =
      Rest("GET", absl::StrCat(kMission, ":currents?time=2001-01-01T00:00:00Z"), acme_);
  ExpectRestError(early, 400, "OUT_OF_RANGE");
  EXPECT_NE(ErrorMessage(early.body).find("outside the forecast"), std::string::npos);
  ExpectRestError(Rest("GET", absl::StrCat(kMission, ":currents?stride=-1"), acme_), 400,
                  "INVALID_ARGUMENT");
  ExpectRestError(Rest("GET", "/v1/operators/acme/missions/nope:land", acme_), 404, "NOT_FOUND");
  ExpectRestError(Rest("GET", absl::StrCat(kMission, ":land"), other_), 403, "PERMISSION_DENIED");
  // A time inside the forecast is answered at that time.
  const std::string mid = TimeUtil::ToString(TimeUtil::SecondsToTimestamp(
      (c1.valid_start().seconds() + c1.valid_end().seconds()) / 2 / 3600 * 3600));
  RestResult at = Rest("GET", absl::StrCat(kMission, ":currents?time=", mid), acme_);
  ASSERT_EQ(at.status, 200) << at.body;
  v1::CurrentField cm;
  ASSERT_TRUE(ParseJson(at.body, &cm));
  EXPECT_EQ(TimeUtil::ToString(cm.time()), mid);
  EXPECT_LE(cm.lon_deg_size() * cm.lat_deg_size(), 2500);  // the default budget
}

TEST_F(MapE2eTest, PageConditionalGetsAndNoCorsByDefault) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  const int port = server_->http_port();
  Http page = Call(port, "GET", "/", {});
  ASSERT_EQ(page.status, 200);
  EXPECT_EQ(page.Header("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("<script type=\"module\" src=\"/js/app.js\">"), std::string::npos);
  const std::string csp = page.Header("Content-Security-Policy");
  EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << csp;
  EXPECT_EQ(csp.find("unsafe-inline"), std::string::npos) << csp;
  EXPECT_EQ(page.Header("X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(page.Header("Referrer-Policy"), "no-referrer");
  const std::string etag = page.Header("ETag");
  ASSERT_NE(etag, "<none>");
  EXPECT_EQ(Call(port, "GET", "/", {{"If-None-Match", etag}}).status, 304);
  Http gz = Call(port, "GET", "/js/app.js", {{"Accept-Encoding", "gzip"}});
  EXPECT_EQ(gz.status, 200);
  EXPECT_EQ(gz.Header("Content-Encoding"), "gzip");
  EXPECT_EQ(gz.Header("Vary"), "Accept-Encoding");
  Http plain = Call(port, "GET", "/js/app.js", {});
  EXPECT_EQ(plain.Header("Content-Encoding"), "<none>");
  EXPECT_GT(plain.body.size(), gz.body.size());
  EXPECT_EQ(Call(port, "GET", "/vendor/leaflet/leaflet.min.js", {}).status, 200);
  google::protobuf::Struct config;
  ASSERT_TRUE(ParseJson(Call(port, "GET", "/config.json", {}).body, &config));
  EXPECT_EQ(config.fields().at("tile_url").string_value(), "");
  EXPECT_EQ(config.fields().at("api_prefix").string_value(), "/v1");
  EXPECT_EQ(Call(port, "GET", "/nope.js", {}).status, 404);

  // The API: a GET answer carries an ETag and revalidates to 304 with no body.
  Http list = Get("/v1/operators/acme/missions");
  ASSERT_EQ(list.status, 200) << list.body;
  const std::string api_etag = list.Header("ETag");
  ASSERT_NE(api_etag, "<none>");
  EXPECT_EQ(list.Header("X-Content-Type-Options"), "nosniff");
  Http again = Get("/v1/operators/acme/missions", {{"If-None-Match", api_etag}});
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());
  // A change gives a new validator.
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  Http changed = Get("/v1/operators/acme/missions", {{"If-None-Match", api_etag}});
  EXPECT_EQ(changed.status, 200);
  EXPECT_NE(changed.Header("ETag"), api_etag);

  // JSON of 1 KiB or more goes gzipped to a client that accepts it, under its own validator.
  for (const char* id : {"m2", "m3", "m4"}) {
    std::string body = kMissionBody;
    body.replace(body.find("\"m1\""), 4, absl::StrCat("\"", id, "\""));
    ASSERT_EQ(Rest("POST", "/v1/operators/acme/missions", acme_, body).status, 200) << id;
  }
  Http plain_list = Get("/v1/operators/acme/missions");
  ASSERT_GE(plain_list.body.size(), 1024u) << plain_list.body;
  EXPECT_EQ(plain_list.Header("Vary"), "Accept-Encoding");
  Http gz_list = Get("/v1/operators/acme/missions", {{"Accept-Encoding", "gzip"}});
  ASSERT_EQ(gz_list.status, 200);
  EXPECT_EQ(gz_list.Header("Content-Encoding"), "gzip");
  ASSERT_GE(gz_list.body.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(gz_list.body[0]), 0x1f);
  EXPECT_LT(gz_list.body.size(), plain_list.body.size());
  const std::string gz_tag = gz_list.Header("ETag");
  EXPECT_EQ(gz_tag,
            plain_list.Header("ETag").substr(0, plain_list.Header("ETag").size() - 1) + "-gz\"");
  EXPECT_EQ(
      Get("/v1/operators/acme/missions", {{"Accept-Encoding", "gzip"}, {"If-None-Match", gz_tag}})
          .status,
      304);
  EXPECT_EQ(Get("/v1/operators/acme/missions", {{"If-None-Match", gz_tag}}).status, 304);
  // Small answers stay plain.
  EXPECT_EQ(Get("/v1/caller", {{"Accept-Encoding", "gzip"}}).Header("Content-Encoding"), "<none>");

  // No CORS unless configured.
  Http cross = Get("/v1/operators/acme/missions", {{"Origin", "https://evil.example"}});
  EXPECT_EQ(cross.Header("Access-Control-Allow-Origin"), "<none>");
  Http pre = Call(port, "OPTIONS", "/v1/operators/acme/missions",
                  {{"Origin", "https://evil.example"}, {"Access-Control-Request-Method", "GET"}});
  EXPECT_NE(pre.status, 204);
  EXPECT_EQ(pre.Header("Access-Control-Allow-Origin"), "<none>");
}

TEST_F(MapE2eTest, CorsOriginFlagAndNoDashboardFlag) {
  ASSERT_NO_FATAL_FAILURE(
      StartServer({"--cors-origin", "https://ops.example.org", "--no-dashboard"}));
  const int port = server_->http_port();
  EXPECT_EQ(Call(port, "GET", "/", {}).status, 404);
  Http ok = Get("/v1/operators/acme/missions", {{"Origin", "https://ops.example.org"}});
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(ok.Header("Access-Control-Allow-Origin"), "https://ops.example.org");
  EXPECT_EQ(ok.Header("Vary"), "Origin");
  Http pre = Call(port, "OPTIONS", "/v1/operators/acme/missions",
                  {{"Origin", "https://ops.example.org"},
                   {"Access-Control-Request-Method", "POST"},
                   {"Access-Control-Request-Headers", "authorization"}});
  EXPECT_EQ(pre.status, 204);
  EXPECT_NE(pre.Header("Access-Control-Allow-Headers").find("authorization"), std::string::npos);
  EXPECT_NE(pre.Header("Access-Control-Allow-Methods").find("POST"), std::string::npos);
  Http other = Get("/v1/operators/acme/missions", {{"Origin", "https://evil.example"}});
  EXPECT_EQ(other.Header("Access-Control-Allow-Origin"), "<none>");
  // A bad tile URL stops the start.
  ServerProcess p;
  std::string error;
  EXPECT_FALSE(p.Start(Path("D2"), Path("bad-tile.log"), {"--dashboard-tile-url", "ftp://x/{z}"},
                       &error, 20));
  EXPECT_NE(error.find("dashboard-tile-url"), std::string::npos) << error;
  // A tile server: the page learns its URL, and only its origin joins img-src.
  ServerProcess tiles;
  ASSERT_TRUE(tiles.Start(Path("D3"), Path("tiles.log"),
                          {"--dashboard-tile-url", "https://tiles.example.org/osm/{z}/{x}/{y}.png"},
                          &error, 20))
      << error;
  google::protobuf::Struct config;
  ASSERT_TRUE(ParseJson(Call(tiles.http_port(), "GET", "/config.json", {}).body, &config));
  EXPECT_EQ(config.fields().at("tile_url").string_value(),
            "https://tiles.example.org/osm/{z}/{x}/{y}.png");
  const std::string csp = Call(tiles.http_port(), "GET", "/", {}).Header("Content-Security-Policy");
  EXPECT_NE(csp.find("img-src 'self' data: https://tiles.example.org;"), std::string::npos) << csp;
  EXPECT_NE(csp.find("connect-src 'self';"), std::string::npos) << csp;
}

}  // namespace
}  // namespace hh::test
