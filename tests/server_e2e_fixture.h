// The fixture of the hitchhiked end-to-end tests (server_*_e2e_test.cc): a ServerFixture that
// starts the real daemon on loopback ports (restartable on the same data dir), imports the GOFS
// sample forecast, creates the Washington-coast mission m1 and waits for it to be READY, plus
// REST heading, health and error helpers and two synthetic forecast cycles for hot swaps.
#ifndef HITCHHIKE_TESTS_SERVER_E2E_FIXTURE_H_
#define HITCHHIKE_TESTS_SERVER_E2E_FIXTURE_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/planning.pb.h"
#include "tests/cli_util.h"
#include "tests/server_util.h"

namespace hh::test {

namespace v1 = ::hitchhike::v1;

inline constexpr char kGofs[] = HH_SHARED_DATA_DIR "/hycom/gofs31_glby008_wa-coast_3h.nc";
inline constexpr char kMission[] = "/v1/operators/acme/missions/m1";
inline constexpr char kMissionBody[] =
    R"({"mission_id":"m1","target":{"lon_deg":-125.3,"lat_deg":47.6},"target_radius_m":5000,)"
    R"("u_max_mps":0.5,"objective":"NAVIGATION"})";

inline std::string HeadingBody(double lon, double lat, const std::string& time) {
  return absl::StrCat(R"({"position":{"lon_deg":)", lon, R"(,"lat_deg":)", lat, R"(},"time":")",
                      time, R"("})");
}

class ServerE2eTest : public ServerFixture {
 protected:
  void StartServer(std::vector<std::string> extra = {}) {
    server_ = std::make_unique<ServerProcess>();
    std::string error;
    ASSERT_TRUE(
        server_->Start(data_, Path(absl::StrCat("server", ++starts_, ".log")), extra, &error))
        << error;
  }

  void ImportGofs() {
    RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import", "--file",
           kGofs, "--wait", "--json"});
  }

  void CreateMission() {
    RestResult r = Rest("POST", "/v1/operators/acme/missions", acme_, kMissionBody);
    ASSERT_EQ(r.status, 200) << r.body;
  }

  // Polls the mission until READY (120 s: sanitizer builds solve slowly); returns it.
  v1::Mission WaitReady() {
    v1::Mission m;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      RestResult r = Rest("GET", kMission, acme_);
      m.Clear();
      EXPECT_EQ(r.status, 200) << r.body;
      if (r.status == 200 && ParseJson(r.body, &m) && m.value_state() == v1::Mission::READY) {
        return m;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "mission not READY after 120 s: " << m.ShortDebugString() << "\nlog:\n"
                  << server_->Log();
    return m;
  }

  v1::HeadingAnswer RestHeading(double lon, double lat, const std::string& time) {
    RestResult r =
        Rest("POST", absl::StrCat(kMission, ":computeHeading"), acme_, HeadingBody(lon, lat, time));
    v1::HeadingAnswer a;
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_TRUE(ParseJson(r.body, &a)) << r.body;
    return a;
  }

  void ExpectHealthy() {
    RestResult h = RestCall(server_->http_port(), "GET", "/v1/health", "", "", false);
    EXPECT_EQ(h.status, 200) << h.body;
    EXPECT_NE(h.body.find(R"("status":"SERVING")"), std::string::npos) << h.body;
  }

  // Two synthetic forecast cycles (issued 2024-01-01 and 2024-01-02, 5-day horizons) over a 2 deg
  // box at `resolution_deg`: every time from 2024-01-02 to 2024-01-06 is valid in both.
  std::vector<std::string> SynthCycles(const std::string& dir, double resolution_deg) {
    RunOk({"synth", "ocean", "--region", "-90,24,-88,26", "--start", "2024-01-01T00:00:00Z",
           "--days", "2", "--resolution-deg", absl::StrCat(resolution_deg), "--out-dir", dir});
    std::vector<std::string> files;
    for (const char* day : {"20240101", "20240102"}) {
      for (const auto& e :
           std::filesystem::directory_iterator(absl::StrCat(dir, "/forecasts/", day))) {
        files.push_back(e.path().string());
      }
    }
    return files;
  }

  int starts_ = 0;
};

inline void ExpectRestError(const RestResult& r, int code, const std::string& status) {
  EXPECT_EQ(r.status, code) << r.body;
  EXPECT_EQ(ErrorStatus(r.body), status) << r.body;
}

// Close within the CLI's printed precision (`query --json` rounds) or 1e-6 relative.
inline void ExpectNear(double got, double want, double printed_half_ulp, const std::string& what) {
  const double tol = std::max(1e-6 * std::fabs(want), printed_half_ulp * 1.000001);
  EXPECT_NEAR(got, want, tol) << what;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_SERVER_E2E_FIXTURE_H_
