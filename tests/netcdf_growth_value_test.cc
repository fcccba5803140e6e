// A growth value function (hj/growth_solve.h) through the value-function NetCDF files
// (server/ingest/netcdf/netcdf_value.h): values, kind, objective and discount survive, and the
// value is labelled a dimensionless log mass ratio, not seconds.
#include <gtest/gtest.h>
#include <netcdf.h>

#include <cmath>

#include "server/ingest/netcdf/netcdf_value.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/growth/growth_field.h"
#include "server/planning/hj/growth_solve.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

constexpr double kT0 = 1718841600;

TEST(GrowthValueFile, RoundTrip) {
  const LonLatGrid g = *LonLatGrid::Create(0, 0, 0.1, 0.1, 21, 21);
  auto flow = SampleFlow(UniformFlow(0.1, 0), g, {kT0});
  std::vector<float> temp(g.size(), 21.0f);
  auto t = ScalarField::Create(g, {kT0}, temp, "thetao", "degC", "test");
  growth::GrowthFieldOptions o;
  o.species = *growth::SpeciesPreset("tropical");
  o.t_start_unix_s = kT0;
  o.t_end_unix_s = kT0 + 86400;
  auto field = GrowthFieldFor(*flow, {&*t, nullptr, nullptr, nullptr}, o);
  ASSERT_TRUE(field.ok()) << field.status();
  GrowthProblemSpec spec;
  spec.u_max_mps = 0.2;
  spec.t_start_unix_s = kT0;
  spec.t_end_unix_s = kT0 + 86400;
  spec.discount_tau_s = 1296000;
  SolverOptions so;
  so.output_interval_s = 6 * 3600;
  auto vf = SolveGrowth(*flow, **field, spec, so);
  ASSERT_TRUE(vf.ok()) << vf.status();
  const std::string path = test::TestTempDir() + "/growth.nc";
  ASSERT_TRUE(WriteValueNetcdf(*vf, path).ok());
  auto back = ReadValueNetcdf(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->meta().kind, "running-cost");
  EXPECT_EQ(back->meta().objective, Objective::kMaximize);
  EXPECT_DOUBLE_EQ(back->meta().discount_tau_s, 1296000);
  ASSERT_EQ(back->num_slices(), vf->num_slices());
  for (int k = 0; k < vf->num_slices(); ++k) {
    for (size_t c = 0; c < g.size(); ++c) ASSERT_EQ(back->slice(k)[c], vf->slice(k)[c]);
  }
  int nc, v;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR);
  ASSERT_EQ(nc_inq_varid(nc, "value", &v), NC_NOERR);
  char units[8] = {0};
  size_t len = 0;
  ASSERT_EQ(nc_inq_attlen(nc, v, "units", &len), NC_NOERR);
  ASSERT_LT(len, sizeof(units));
  nc_get_att_text(nc, v, "units", units);
  nc_close(nc);
  EXPECT_STREQ(units, "1");
}

}  // namespace
}  // namespace hh
