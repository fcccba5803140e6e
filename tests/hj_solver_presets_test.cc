// Solver presets and scheme names (server/planning/hj/solver_presets.h).
#include <gtest/gtest.h>

#include "server/planning/hj/solver_presets.h"

namespace hh {
namespace {

TEST(SolverPresets, AccuracyNamesTheSchemes) {
  EXPECT_EQ(SolverPreset(Accuracy::kLow).scheme, SpatialScheme::kFirstOrder);
  EXPECT_EQ(SolverPreset(Accuracy::kLow).time_scheme, TimeScheme::kRk1);
  EXPECT_EQ(SolverPreset(Accuracy::kMedium).scheme, SpatialScheme::kEno2);
  EXPECT_EQ(SolverPreset(Accuracy::kMedium).time_scheme, TimeScheme::kRk2);
  EXPECT_EQ(SolverPreset(Accuracy::kVeryHigh).scheme, SpatialScheme::kWeno5);
  EXPECT_EQ(SolverPreset(Accuracy::kVeryHigh).time_scheme, TimeScheme::kRk3);
  // The default every caller starts from.
  const SolverOptions d = SolverPreset();
  EXPECT_EQ(d.scheme, SpatialScheme::kWeno3);
  EXPECT_EQ(d.time_scheme, TimeScheme::kRk3);
  EXPECT_EQ(d.output_interval_s, SolverOptions{}.output_interval_s);
  EXPECT_TRUE(d.nested_ttr_caps);
}

TEST(SolverPresets, SchemeNamesOverrideOrFail) {
  SolverOptions base = SolverPreset(Accuracy::kLow);
  base.cfl = 0.5;
  const absl::StatusOr<SolverOptions> w = WithSchemeNames(base, "weno5", "");
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->scheme, SpatialScheme::kWeno5);
  EXPECT_EQ(w->time_scheme, TimeScheme::kRk1);  // empty: kept
  EXPECT_EQ(w->cfl, 0.5);                       // the rest untouched
  EXPECT_EQ(WithSchemeNames(base, "", "rk3")->time_scheme, TimeScheme::kRk3);
  const absl::Status bad = WithSchemeNames(base, "weno7", "rk3").status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("weno7"), std::string::npos) << bad;
  EXPECT_NE(bad.message().find("first|eno2|weno3|weno5"), std::string::npos) << bad;
  const absl::Status bad_t = WithSchemeNames(base, "", "rk9").status();
  EXPECT_NE(bad_t.message().find("time scheme"), std::string::npos) << bad_t;
  EXPECT_NE(bad_t.message().find("rk9"), std::string::npos) << bad_t;
}

}  // namespace
}  // namespace hh
