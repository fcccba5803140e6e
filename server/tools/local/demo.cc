// `hitchhike demo`: the README's first command until the server exists. Writes an analytic,
// periodic double gyre as CF NetCDF, plans a mission on it through the same file path a user
// would (ReadCurrents -> SolveBackward -> WriteValueNetcdf -> ReadValueNetcdf), then follows
// the closed-loop track on the true gyre and prints headings and time-to-reach along it.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "absl/strings/str_format.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/sim/closed_loop.h"
#include "server/tools/local/commands.h"

namespace hh::cli {

int RunDemo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir =
      a.out_dir.empty() ? fs::temp_directory_path() / "hitchhike-demo" : fs::path(a.out_dir);
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "error: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return 2;
  }
  const double t0 = 1704067200.0;  // 2024-01-01T00:00:00Z
  const double lon0 = -92, lon1 = -88, lat0 = 24, lat1 = 26, horizon_s = 5 * 86400.0;
  const AnalyticFlow gyre = DoubleGyreFlow(lon0, lon1, lat0, lat1, 1.0, 0.25, 2 * 86400.0, t0);
  auto grid = LonLatGrid::Create(lon0, lat0, 0.025, 0.025, 161, 81);
  auto field = SampleFlow(gyre, *grid, EvenTimes(t0, horizon_s, 3 * 3600.0));
  if (!field.ok()) return 1;
  const std::string currents = (dir / "double_gyre.nc").string();
  const std::string value = (dir / "demo_value.nc").string();
  if (auto s = WriteCfCurrents(*field, currents, {{"title", "Hitchhike demo double gyre"}});
      !s.ok()) {
    std::fprintf(stderr, "error: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  auto flow = ReadCurrents({currents});
  if (!flow.ok()) return 1;
  const double start_lon = -91.8, start_lat = 24.3, u_max = 0.1;
  const TargetDisk target{-90.6, 25.3, 20e3};
  std::printf(
      "Hitchhike demo: periodic double gyre (peak 1.0 m/s, period 2 days) on %g..%g E, %g..%g N\n",
      lon0, lon1, lat0, lat1);
  std::printf(
      "vessel u_max %.2f m/s from (%.2f, %.2f) to a %.0f km target at (%.2f, %.2f); "
      "straight-line distance %.0f km\n",
      u_max, start_lon, start_lat, target.radius_m / 1e3, target.lon_deg, target.lat_deg,
      GreatCircleDistanceM(start_lon, start_lat, target.lon_deg, target.lat_deg) / 1e3);
  auto problem = MakeReachProblem(*flow, target, u_max, t0, horizon_s);
  if (!problem.ok()) return 1;
  SolverOptions opt;
  opt.threads = std::max(1, a.threads);
  SolveStats st;
  auto solved = SolveBackward(*problem, *flow, opt, &st);
  if (!solved.ok() || !WriteValueNetcdf(*solved, value).ok()) return 1;
  std::printf("solved %s/RK3 on %d x %d nodes over %.0f h: %d steps in %.2f s\n",
              SchemeName(opt.scheme).c_str(), solved->grid().nlon, solved->grid().nlat,
              horizon_s / 3600, st.steps, st.wall_s);
  auto vf = ReadValueNetcdf(value);
  if (!vf.ok()) return 1;
  auto first = QueryPoint(*vf, start_lon, start_lat, t0);
  if (!first.ok()) return 1;
  if (!first->ttr_s) {
    std::printf("target not reachable within the horizon (closest approach %.0f m)\n",
                first->closest_approach_m.value_or(NAN));
    return 0;
  }
  std::printf("predicted time-to-reach from %s: %.1f h (arrival %s)\n\n", FormatRfc3339(t0).c_str(),
              *first->ttr_s / 3600, FormatRfc3339(*first->arrival_unix_s).c_str());
  const Track track =
      SimulateClosedLoop(*vf, gyre.at, nullptr, start_lon, start_lat, t0, t0 + horizon_s, 600.0);
  std::printf("%-20s %9s %8s %11s %7s %10s\n", "time (UTC)", "lon", "lat", "heading_deg", "thrust",
              "ttr_h");
  for (size_t k = 0; k < track.points.size(); ++k) {
    const TrackPoint& p = track.points[k];
    if (k % 36 != 0 && k + 1 != track.points.size()) continue;  // every 6 h, and the last
    std::printf("%-20s %9.3f %8.3f %11s %7.2f %10s\n", FormatRfc3339(p.t_unix_s).c_str(), p.lon_deg,
                p.lat_deg,
                std::isnan(p.heading_deg) ? "-" : absl::StrFormat("%.1f", p.heading_deg).c_str(),
                p.thrust_fraction,
                std::isnan(p.ttr_s) ? "-" : absl::StrFormat("%.1f", p.ttr_s / 3600).c_str());
  }
  const TrackPoint& last = track.points.back();
  std::printf("\nclosed loop: %s after %.1f h (predicted %.1f h); files in %s\n",
              TrackStatusName(track.status).c_str(), (last.t_unix_s - t0) / 3600,
              *first->ttr_s / 3600, dir.c_str());
  std::printf("try: hitchhike query --value %s --lon %.2f --lat %.2f --time %s --json\n",
              value.c_str(), start_lon, start_lat, FormatRfc3339(t0).c_str());
  return 0;
}

}  // namespace hh::cli
