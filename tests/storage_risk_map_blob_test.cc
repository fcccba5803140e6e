// storage/risk_map_blob.h: a regional risk map survives the blob round trip bit for bit
// (probabilities, quantiles, mask, metadata), is published atomically, and a blob of another kind
// or a damaged file is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "storage/risk_map_blob.h"
#include "storage/value_blob.h"
#include "tests/risk_map_test_util.h"
#include "tests/temp_dir.h"

namespace hh::storage {
namespace {

TEST(RiskMapBlob, RoundTripsBitForBit) {
  const std::string dir = test::FreshTestDir("risk_map_blob");
  RiskMap m = test::MakeMap();
  m.obstacle[3] = 1;
  m.probability[m.ProbabilityIndex(1, 1, 3)] = std::numeric_limits<float>::quiet_NaN();
  m.time_to_strand_p90_s[m.CellIndex(2, 7)] = std::numeric_limits<float>::infinity();
  m.error_rmse_mps = 0.2;
  m.error_model = "fourier-modes rmse=0.2 m/s";
  m.forecast_id = "F1";
  m.forecast_end_unix_s = 1000 + 5 * 86400.0;
  m.dt_s = 3600;
  auto path = PublishRiskMapBlob(dir, "v1-F1.risk.hhb", m, {{"mission", "operators/a/missions/m"}});
  ASSERT_TRUE(path.ok()) << path.status();
  auto back = LoadRiskMapBlob(*path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->grid.nlon, m.grid.nlon);
  EXPECT_DOUBLE_EQ(back->grid.lon0_deg, m.grid.lon0_deg);
  EXPECT_EQ(back->starts_unix_s, m.starts_unix_s);
  EXPECT_EQ(back->horizons_s, m.horizons_s);
  ASSERT_EQ(back->probability.size(), m.probability.size());
  for (size_t k = 0; k < m.probability.size(); ++k) {
    if (std::isnan(m.probability[k])) {
      EXPECT_TRUE(std::isnan(back->probability[k]));
    } else {
      EXPECT_EQ(back->probability[k], m.probability[k]) << k;
    }
  }
  EXPECT_EQ(back->time_to_strand_p50_s, m.time_to_strand_p50_s);
  EXPECT_EQ(back->time_to_strand_p90_s, m.time_to_strand_p90_s);
  EXPECT_EQ(back->obstacle, m.obstacle);
  EXPECT_EQ(back->members, 20);
  EXPECT_EQ(back->error_model, m.error_model);
  EXPECT_EQ(back->forecast_id, "F1");
  EXPECT_DOUBLE_EQ(back->forecast_end_unix_s, m.forecast_end_unix_s);
  EXPECT_DOUBLE_EQ(back->dt_s, 3600);
}

TEST(RiskMapBlob, RefusesAnotherKindADamagedFileAndAnInvalidMap) {
  const std::string dir = test::FreshTestDir("risk_map_blob_bad");
  RiskMap m = test::MakeMap();
  auto path = PublishRiskMapBlob(dir, "m.hhb", m);
  ASSERT_TRUE(path.ok());
  // A flipped payload byte fails the checksum.
  {
    std::fstream f(*path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-5, std::ios::end);
    f.put('\x7f');
  }
  EXPECT_EQ(LoadRiskMapBlob(*path).status().code(), absl::StatusCode::kDataLoss);
  // A forecast-kind blob is not a risk map.
  const std::vector<double> times = {0};
  const std::vector<float> u(m.grid.size(), 0), v(m.grid.size(), 0);
  const std::vector<uint8_t> mask(m.grid.size(), 0);
  BlobSpec spec{.kind = BlobKind::kForecast,
                .grid = m.grid,
                .times_unix_s = times,
                .fields = {u, v},
                .mask = mask,
                .meta = {}};
  ASSERT_TRUE(WriteBlobFile(dir + "/f.hhb", spec).ok());
  EXPECT_EQ(LoadRiskMapBlob(dir + "/f.hhb").status().code(), absl::StatusCode::kFailedPrecondition);
  // An invalid map is not written, and leaves no file.
  m.members = 0;
  EXPECT_FALSE(PublishRiskMapBlob(dir, "bad.hhb", m).ok());
  EXPECT_FALSE(std::ifstream(dir + "/bad.hhb").good());
}

}  // namespace
}  // namespace hh::storage
