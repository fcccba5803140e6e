// Navigation evaluation (issue 5 §3, §6): generated missions are feasible (every one is reached
// by best in hindsight, checked by an independent closed loop that replans on the truth every
// day), starts respect the region, window and land distance (great circle from the start point
// itself, brute force), generation is deterministic per index; bad regions are refused; the run
// resumes from a torn journal with identical records, skips and counts infeasible missions
// (issue 10 §5), and a failed start leaves no options.json; the mission forecast RMSE against
// hand-made forecasts; report files.
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/controllers.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/eval/missions.h"
#include "server/sim/eval/navigation.h"
#include "server/sim/eval/report.h"
#include "server/sim/synth/random.h"
#include "server/sim/synth/synthetic_ocean.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

SyntheticOceanOptions SmallOcean() {
  SyntheticOceanOptions o;
  o.lon0_deg = -88;
  o.lat0_deg = 23;
  o.lon1_deg = -85;
  o.lat1_deg = 26;
  // 0.05 deg: at 0.1 deg the solver's TTR on this jet-and-eddy field is off by up to 2x (the
  // closed loop still arrives); see docs/results.md.
  o.resolution_deg = 0.05;
  o.days = 8;
  o.seed = 3;
  // A land block in the north-west corner, so starts must keep their distance from it.
  auto g = SyntheticOceanGrid(o);
  EXPECT_TRUE(g.ok());
  o.land_mask.assign(g->size(), 0);
  for (int j = 0; j < g->nlat; ++j)
    for (int i = 0; i < g->nlon; ++i)
      if (g->lon_deg(i) < -87.3 && g->lat_deg(j) > 25.2) o.land_mask[g->index(i, j)] = 1;
  return o;
}

std::shared_ptr<const FlowField> Truth() {
  static auto* truth = [] {
    auto f = SynthesizeTruth(SmallOcean());
    EXPECT_TRUE(f.ok()) << f.status();
    return new std::shared_ptr<const FlowField>(std::make_shared<const FlowField>(*std::move(f)));
  }();
  return *truth;
}

MissionGenOptions Gen() {
  MissionGenOptions g;
  g.lon0_deg = -87.8;
  g.lat0_deg = 23.2;
  g.lon1_deg = -85.2;
  g.lat1_deg = 25.8;
  g.window_start_unix_s = kT0;
  g.window_end_unix_s = kT0 + 36 * 3600;
  g.seed = 7;
  g.min_land_distance_km = 30;
  g.u_max_mps = 0.1;
  g.lead_min_s = 20 * 3600;
  g.lead_max_s = 60 * 3600;
  g.t_max_s = 100 * 3600;
  g.solver.scheme = SpatialScheme::kWeno3;
  g.solver.output_interval_s = 1800;
  // The controllers' solves: generation and resumption do not hinge on the nested TTR caps.
  g.solver.nested_ttr_caps = false;
  // The path draw: the checks below walk the recorded path, and the consistency figures are the
  // path draw's. The forward draw has its own test.
  g.draw = MissionDraw::kConstantControl;
  return g;
}

// Brute force: the great-circle distance from a point to the nearest land node of the grid.
double NearestLandKm(const FlowField& f, double lon, double lat) {
  const LonLatGrid& g = f.grid();
  double best = INFINITY;
  for (int j = 0; j < g.nlat; ++j)
    for (int i = 0; i < g.nlon; ++i)
      if (f.land_mask()[g.index(i, j)])
        best = std::min(best, GreatCircleDistanceM(lon, lat, g.lon_deg(i), g.lat_deg(j)) / 1000);
  return best;
}

// Starts are jittered within their node's cell; the start point itself (not only its node)
// keeps the land distance. Many starts drawn around the land block, where a good share of the
// start nodes are within a cell of the limit (so a half-cell jitter towards the coast would break
// it: the test counts those near the limit to be sure it could fail).
TEST(MissionGeneration, StartsKeepTheLandDistanceByGreatCircleFromTheStartPoint) {
  auto truth = Truth();
  MissionGenOptions g = Gen();
  g.lon0_deg = -88;
  g.lon1_deg = -86.6;
  g.lat0_deg = 24.4;
  g.lat1_deg = 26;
  g.min_land_distance_km = 30;
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  const double cell_km = 0.05 * kDegToRad * kEarthRadiusM / 1000;
  int near_limit = 0;
  for (int k = 0; k < 3000; ++k) {
    synth::Rng rng(synth::MixSeed(11, static_cast<uint64_t>(k)));
    const sim::Mission m = DrawStart(*truth, *nodes, g, rng);
    const double d = NearestLandKm(*truth, m.start_lon_deg, m.start_lat_deg);
    ASSERT_GE(d, g.min_land_distance_km)
        << "start " << k << " at " << m.start_lon_deg << ", " << m.start_lat_deg;
    near_limit += d < g.min_land_distance_km + cell_km;
    EXPECT_GE(m.start_lon_deg, g.lon0_deg - 0.025);
    EXPECT_LE(m.start_lon_deg, g.lon1_deg + 0.025);
    EXPECT_GE(m.start_unix_s, g.window_start_unix_s);
    EXPECT_LE(m.start_unix_s, g.window_end_unix_s);
  }
  EXPECT_GT(near_limit, 100);
}

TEST(MissionGeneration, EveryMissionIsReachedByBestInHindsightAndRespectsTheDraw) {
  auto truth = Truth();
  const MissionGenOptions g = Gen();
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  const std::vector<float> land_km = DistanceToObstacleKm(truth->grid(), truth->land_mask());
  const double radius_m = 0.1 * kDegToRad * kEarthRadiusM;
  for (int i = 0; i < 6; ++i) {
    auto m = GenerateMission(*truth, *nodes, g, i);
    ASSERT_TRUE(m.ok()) << m.status();
    const sim::Mission& ms = m->mission;
    EXPECT_GE(ms.start_unix_s, g.window_start_unix_s);
    EXPECT_LE(ms.start_unix_s, g.window_end_unix_s);
    // Within half a cell of a region node that is >= 30 km from land.
    EXPECT_GE(ms.start_lon_deg, g.lon0_deg - 0.05);
    EXPECT_LE(ms.start_lat_deg, g.lat1_deg + 0.05);
    const LonLatGrid& grid = truth->grid();
    const int ni = static_cast<int>(std::lround(grid.FracLon(ms.start_lon_deg)));
    const int nj = static_cast<int>(std::lround(grid.FracLat(ms.start_lat_deg)));
    EXPECT_GE(land_km[grid.index(ni, nj)], 30.0f);
    EXPECT_GE(NearestLandKm(*truth, ms.start_lon_deg, ms.start_lat_deg), 30.0) << "mission " << i;
    EXPECT_NEAR(ms.target.radius_m, radius_m, 1e-6);
    EXPECT_GE(GreatCircleDistanceM(ms.start_lon_deg, ms.start_lat_deg, ms.target.lon_deg,
                                   ms.target.lat_deg),
              2 * radius_m);
    EXPECT_GE(m->lead_s, g.lead_min_s);
    EXPECT_LE(m->lead_s, g.lead_max_s);
    // The target is in the true forward reachable set at `lead`: the recorded constant control,
    // integrated on the truth from the start for `lead`, ends on the target centre.
    EXPECT_GE(m->path_control.thrust_fraction, 0.0);
    EXPECT_LE(m->path_control.thrust_fraction, 1.0);
    sim::Mission path = ms;
    path.t_max_s = m->lead_s;
    path.target = TargetDisk{ms.start_lon_deg + 180, -ms.start_lat_deg, 1.0};  // never reached
    sim::ConstantController walker(m->path_control);
    sim::TruthSource ignored(truth);
    auto walked = sim::Simulate(path, *truth, ignored, walker, g.sim);
    ASSERT_TRUE(walked.ok()) << walked.status();
    EXPECT_EQ(walked->status, sim::Status::kTimeout) << "the path stranded or left the domain";
    EXPECT_LT(GreatCircleDistanceM(walked->track.back().lon_deg, walked->track.back().lat_deg,
                                   ms.target.lon_deg, ms.target.lat_deg),
              1.0);
    // The independent bound: that path reaches the centre at `lead`, so the disk is reached no
    // later, and the truth solve's TTR (best in hindsight) cannot be longer, up to the scheme's
    // error (docs/results.md: about 1 % on the truth solve's grid).
    EXPECT_LE(m->hindsight_ttr_s, 1.03 * m->lead_s) << "mission " << i;
    EXPECT_EQ(m->hindsight.status, sim::Status::kSuccess);

    // Independent check: MTR replanning every day on the truth reaches it too.
    sim::TruthSource truth_source(truth);
    sim::MtrController mtr(g.solver);
    auto r = sim::Simulate(ms, *truth, truth_source, mtr, g.sim);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, sim::Status::kSuccess) << "mission " << i;
    EXPECT_NEAR(r->arrival_unix_s, m->hindsight.arrival_unix_s, 0.05 * m->hindsight_ttr_s + 1800);
  }
}

// The forward draw (missions.h): targets from the true forward reachable set, at an earliest
// arrival in the lead range. Its lead and best in hindsight's TTR come from two independent
// solves (forward fixed-time on the reversed truth, backward multi-time reachability), so they
// agree only to the schemes' error on this eddy field: 16 missions read TTR/lead 0.81-1.23,
// median 1.00 (on a grid twice as coarse 0.63-1.17: the tolerance below would catch it).
TEST(MissionGeneration, ForwardDrawTargetsAreInTheForwardReachableSetAtTheirLead) {
  auto truth = Truth();
  MissionGenOptions g = Gen();
  g.draw = MissionDraw::kForwardReach;
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  std::vector<double> off;
  const int n = test::kSanitized ? 3 : 8;
  for (int i = 0; i < n; ++i) {
    auto m = GenerateMission(*truth, *nodes, g, i);
    ASSERT_TRUE(m.ok()) << m.status();
    EXPECT_GE(m->lead_s, g.lead_min_s) << "mission " << i;
    EXPECT_LE(m->lead_s, g.lead_max_s) << "mission " << i;
    EXPECT_GE(GreatCircleDistanceM(m->mission.start_lon_deg, m->mission.start_lat_deg,
                                   m->mission.target.lon_deg, m->mission.target.lat_deg),
              2 * m->mission.target.radius_m);
    EXPECT_TRUE(std::isnan(m->path_control.heading_deg));  // no path behind it
    EXPECT_EQ(m->hindsight.status, sim::Status::kSuccess);
    const double r = m->hindsight_ttr_s / m->lead_s;
    EXPECT_GT(r, 0.75) << "mission " << i;
    EXPECT_LT(r, 1.3) << "mission " << i;
    off.push_back(std::abs(r - 1));
  }
  EXPECT_LT(Quantile(off, 0.5), 0.1);
  // The same index draws a different target from the paths draw.
  auto a = GenerateMission(*truth, *nodes, Gen(), 0);
  auto b = GenerateMission(*truth, *nodes, g, 0);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->mission.target.lon_deg, b->mission.target.lon_deg);
  EXPECT_EQ(ParseMissionDraw("teleport").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*ParseMissionDraw(MissionDrawName(MissionDraw::kForwardReach)),
            MissionDraw::kForwardReach);
}

// Lagrangian consistency of the reference (issue 10 §5): best in hindsight, following its own
// heading on the truth, arrives when its TTR says: a median within 2 % and a p90 within 5 % over
// the missions. With the controllers' planning grid (target >= 2 cells instead of 4) the 24
// missions read a median of 1.033 and a p90 of 1.117.
TEST(MissionGeneration, BestInHindsightArrivesWhenItsTtrSays) {
  // A statistic over 24 missions (3 minutes under ASan); the same generation code runs under the
  // sanitizers in EveryMissionIsReachedByBestInHindsightAndRespectsTheDraw.
  if (test::kSanitized) GTEST_SKIP() << "numerical statistic, run in the optimised build";
  auto truth = Truth();
  MissionGenOptions g = Gen();
  g.window_end_unix_s = kT0 + 72 * 3600;
  g.lead_max_s = 90 * 3600;
  g.t_max_s = 110 * 3600;
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  std::vector<double> ratios;
  for (int i = 0; i < 24; ++i) {
    auto m = GenerateMission(*truth, *nodes, g, i);
    ASSERT_TRUE(m.ok()) << m.status();
    ratios.push_back(m->hindsight_ttr_s / (m->hindsight.arrival_unix_s - m->mission.start_unix_s));
  }
  EXPECT_GE(Quantile(ratios, 0.5), 0.98);
  EXPECT_LE(Quantile(ratios, 0.5), 1.02);
  EXPECT_LE(Quantile(ratios, 0.9), 1.05);
}

TEST(MissionGeneration, IsDeterministicPerIndexAndIndicesDiffer) {
  auto truth = Truth();
  const MissionGenOptions g = Gen();
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok());
  auto a = GenerateMission(*truth, *nodes, g, 4);
  auto b = GenerateMission(*truth, *nodes, g, 4);
  auto c = GenerateMission(*truth, *nodes, g, 5);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->mission.start_lon_deg, b->mission.start_lon_deg);
  EXPECT_EQ(a->mission.target.lat_deg, b->mission.target.lat_deg);
  EXPECT_EQ(a->hindsight.arrival_unix_s, b->hindsight.arrival_unix_s);
  EXPECT_NE(a->mission.start_lon_deg, c->mission.start_lon_deg);
}

TEST(MissionGeneration, RegionOutsideTheGridOrEmptyIsAnInvalidArgument) {
  auto truth = Truth();  // lon -88..-85, lat 23..26
  for (auto [lon0, lat0, lon1, lat1] :
       {std::array<double, 4>{-95, 23.2, -90, 25}, std::array<double, 4>{-87, 23.2, -84, 25},
        std::array<double, 4>{-86, 23.5, -87, 25}, std::array<double, 4>{-87, 24, -86, 24}}) {
    MissionGenOptions g = Gen();
    g.lon0_deg = lon0;
    g.lat0_deg = lat0;
    g.lon1_deg = lon1;
    g.lat1_deg = lat1;
    auto nodes = StartNodes(*truth, g);
    EXPECT_EQ(nodes.status().code(), absl::StatusCode::kInvalidArgument) << lon0 << " " << lon1;
    EXPECT_EQ(CheckMissionGenOptions(*truth, g).code(), absl::StatusCode::kInvalidArgument);
  }
}

TEST(MissionGeneration, RegionWithoutFarWaterFailsClearly) {
  MissionGenOptions g = Gen();
  g.lon0_deg = -88;
  g.lon1_deg = -87.4;
  g.lat0_deg = 25.3;
  g.lat1_deg = 26;  // inside the land block
  auto nodes = StartNodes(*Truth(), g);
  EXPECT_EQ(nodes.status().code(), absl::StatusCode::kFailedPrecondition);
}

// A forecast source whose every cycle is the truth plus a uniform (du, dv) offset over water.
class OffsetSource : public sim::ForecastSource {
 public:
  OffsetSource(std::shared_ptr<const FlowField> truth, float du, float dv) {
    const FlowField& t = *truth;
    std::vector<float> u, v;
    for (int k = 0; k < t.num_times(); ++k) {
      for (size_t q = 0; q < t.grid().size(); ++q) {
        const bool land = t.land_mask()[q];
        u.push_back(land ? NAN : t.u_slice(k)[q] + du);
        v.push_back(land ? NAN : t.v_slice(k)[q] + dv);
      }
    }
    auto f = FlowField::Create(t.grid(), t.times_unix_s(), std::move(u), std::move(v), "offset");
    EXPECT_TRUE(f.ok());
    flow_ = std::make_shared<const FlowField>(*std::move(f));
  }
  absl::StatusOr<sim::ForecastCycle> CycleIssuedAt(double issue) override {
    return sim::ForecastCycle{absl::StrCat("offset-", issue), issue, flow_};
  }

 private:
  std::shared_ptr<const FlowField> flow_;
};

TEST(MissionForecastRmse, IsZeroForTheTruthAndTheOffsetForAnOffsetForecast) {
  auto truth = Truth();
  sim::Mission m;
  m.start_lon_deg = -86.5;
  m.start_lat_deg = 24;
  m.start_unix_s = kT0 + 3600;
  m.target = TargetDisk{-86, 24.5, 11000};
  sim::TruthSource ts(truth);
  auto zero = MissionForecastRmse(*truth, ts, m, kT0 + 50 * 3600, {});
  ASSERT_TRUE(zero.ok()) << zero.status();
  EXPECT_EQ(*zero, 0.0);
  OffsetSource off(truth, 0.3f, -0.4f);
  auto half = MissionForecastRmse(*truth, off, m, kT0 + 50 * 3600, {});
  ASSERT_TRUE(half.ok());
  EXPECT_NEAR(*half, 0.5, 1e-6);  // sqrt(0.3^2 + 0.4^2)
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

constexpr int kSkipMissions = 4;

NavigationRun SmallRun(const std::string& dir) {
  NavigationRun run;
  run.truth = Truth();
  run.forecasts = std::make_shared<OffsetSource>(run.truth, 0.15f, 0.0f);
  run.generation = Gen();
  run.controllers = {"mtr", "naive", "floating"};
  run.controller_config.solver = run.generation.solver;
  run.missions = 4;
  run.threads = 2;
  run.out_dir = dir;
  run.options.set_truth("in-memory synthetic");
  run.options.set_forecast("truth + (0.15, 0) m/s");
  run.options.set_missions(run.missions);
  run.options.set_seed(run.generation.seed);
  return run;
}

TEST(Navigation, ResumesFromATornJournalWithIdenticalRecordsAndReports) {
  const std::string base = test::TestTempDir();
  std::vector<evalpb::MissionRecord> full;
  auto a = RunNavigation(SmallRun(base + "/a"), &full);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(full.size(), 4u);
  ASSERT_EQ(a->controllers_size(), 4);  // hindsight + 3
  EXPECT_EQ(a->controllers(0).controller(), "hindsight");
  EXPECT_EQ(a->controllers(0).success_rate(), 1.0);
  EXPECT_EQ(a->controllers(0).rho_mean(), 1.0);
  EXPECT_EQ(a->controllers(3).controller(), "floating");
  EXPECT_NEAR(a->mean_forecast_rmse_mps(), 0.15, 1e-5);
  for (const auto& rec : full) {
    ASSERT_EQ(rec.runs_size(), 3);
    EXPECT_EQ(rec.hindsight().status(), "success");
    EXPECT_EQ(rec.hindsight().track(0).hours(), 0.0);
    EXPECT_EQ(rec.hindsight().track(0).lon_deg(), rec.start_lon_deg());
  }

  // A second directory with the same options and a journal of two missions plus a torn line.
  fs::create_directories(base + "/b");
  fs::copy_file(base + "/a/options.json", base + "/b/options.json");
  std::istringstream lines(ReadFile(base + "/a/journal.jsonl"));
  std::string l1, l2, l3;
  std::getline(lines, l1);
  std::getline(lines, l2);
  std::getline(lines, l3);
  std::ofstream(base + "/b/journal.jsonl") << l1 << "\n" << l2 << "\n" << l3.substr(0, 40);
  std::vector<evalpb::MissionRecord> resumed;
  std::vector<Progress> seen;
  auto b =
      RunNavigation(SmallRun(base + "/b"), &resumed, [&](const Progress& p) { seen.push_back(p); });
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().resumed, 2);
  EXPECT_EQ(seen.back().done, 4);
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(full[i], resumed[i]))
        << "mission " << i;
  }
  // The rewritten journal holds exactly the four records.
  std::istringstream jb(ReadFile(base + "/b/journal.jsonl"));
  int n = 0;
  for (std::string line; std::getline(jb, line);) ++n;
  EXPECT_EQ(n, 4);

  // Reports.
  ASSERT_TRUE(WriteReports(base + "/b", *b, resumed).ok());
  evalpb::Results parsed;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadFile(base + "/b/results.json"), &parsed)
          .ok());
  EXPECT_EQ(parsed.missions(), 4);
  std::istringstream csv(ReadFile(base + "/b/missions.csv"));
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1 + 4 * 4);  // header + (hindsight + 3 controllers) per mission
  const std::string table = ReadFile(base + "/b/table.md");
  for (const char* name : {"| hindsight |", "| mtr |", "| naive |", "| floating |"}) {
    EXPECT_NE(table.find(name), std::string::npos) << name;
  }
  const std::string geo = ReadFile(base + "/b/tracks.geojson");
  EXPECT_EQ(geo.rfind("{\"type\":\"FeatureCollection\"", 0), 0u);
  size_t lines_n = 0;
  for (size_t p = geo.find("LineString"); p != std::string::npos; p = geo.find("LineString", p + 1))
    ++lines_n;
  EXPECT_EQ(lines_n, 16u);
}

TEST(Navigation, RefusesADirectoryHoldingADifferentRun) {
  const std::string dir = test::TestTempDir() + "/run";
  NavigationRun run = SmallRun(dir);
  run.missions = 1;
  run.options.set_missions(1);
  std::vector<evalpb::MissionRecord> recs;
  ASSERT_TRUE(RunNavigation(run, &recs).ok());
  run.options.set_seed(99);
  run.generation.seed = 99;
  auto again = RunNavigation(run, &recs);
  EXPECT_EQ(again.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(again.status().message().find("different options"), std::string::npos);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// With one draw per mission some indices find no feasible mission: they are skipped (not the end
// of the run), journaled as skipped, counted in the results and the table, and a resumed run
// reuses the journal's verdict instead of drawing again.
TEST(Navigation, InfeasibleMissionsAreSkippedCountedAndResumedAsSkipped) {
  const std::string base = test::TestTempDir();
  auto setup = [&](const std::string& dir) {
    NavigationRun run = SmallRun(dir);
    run.generation.max_attempts = 1;
    run.controllers = {"naive"};
    run.missions = kSkipMissions;
    run.options.set_missions(kSkipMissions);
    return run;
  };
  std::vector<evalpb::MissionRecord> full;
  std::vector<Progress> seen_a;
  auto a =
      RunNavigation(setup(base + "/a"), &full, [&](const Progress& p) { seen_a.push_back(p); });
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_GE(a->skipped_infeasible(), 1) << "the setting must skip at least one mission";
  ASSERT_GE(a->missions(), 1) << "the setting must evaluate at least one mission";
  EXPECT_EQ(a->missions() + a->skipped_infeasible(), kSkipMissions);
  EXPECT_EQ(a->skipped_missions_size(), a->skipped_infeasible());
  EXPECT_EQ(static_cast<int>(full.size()), a->missions());
  EXPECT_EQ(a->controllers(0).missions(), a->missions());  // statistics over evaluated only
  EXPECT_EQ(seen_a.back().skipped, a->skipped_infeasible());
  // Skipped and evaluated indices partition 0..N-1, and a skipped index really is infeasible.
  std::set<int> indices;
  for (const auto& rec : full) {
    EXPECT_FALSE(rec.infeasible());
    indices.insert(rec.index());
  }
  auto nodes = StartNodes(*Truth(), setup("").generation);
  ASSERT_TRUE(nodes.ok());
  for (int i : a->skipped_missions()) {
    EXPECT_TRUE(indices.insert(i).second) << i;
    EXPECT_TRUE(
        IsInfeasibleMission(GenerateMission(*Truth(), *nodes, setup("").generation, i).status()))
        << "mission " << i;
  }
  EXPECT_EQ(indices.size(), static_cast<size_t>(kSkipMissions));
  // Every mission, skipped or not, is one journal line.
  const std::vector<std::string> journal = Lines(ReadFile(base + "/a/journal.jsonl"));
  ASSERT_EQ(journal.size(), static_cast<size_t>(kSkipMissions));
  int skipped_lines = 0;
  for (const std::string& l : journal) skipped_lines += l.find("\"infeasible\":true") != l.npos;
  EXPECT_EQ(skipped_lines, a->skipped_infeasible());

  // Resume from the first half of the journal: identical records and skipped list.
  fs::create_directories(base + "/b");
  fs::copy_file(base + "/a/options.json", base + "/b/options.json");
  {
    std::ofstream j(base + "/b/journal.jsonl");
    for (int k = 0; k < kSkipMissions / 2; ++k) j << journal[k] << "\n";
  }
  std::vector<evalpb::MissionRecord> resumed;
  auto b = RunNavigation(setup(base + "/b"), &resumed);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(full[i], resumed[i])) << i;
  }
  EXPECT_EQ(std::vector<int>(b->skipped_missions().begin(), b->skipped_missions().end()),
            std::vector<int>(a->skipped_missions().begin(), a->skipped_missions().end()));
  EXPECT_EQ(Lines(ReadFile(base + "/b/journal.jsonl")).size(), journal.size());

  // The journal's verdict is final: an evaluated mission journaled as skipped stays skipped
  // (nothing is drawn again on resume).
  fs::create_directories(base + "/c");
  fs::copy_file(base + "/a/options.json", base + "/c/options.json");
  const int evaluated = full[0].index();
  {
    std::ofstream j(base + "/c/journal.jsonl");
    for (const std::string& l : journal) {
      evalpb::MissionRecord r;
      ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(l, &r).ok());
      j << (r.index() == evaluated
                ? absl::StrCat("{\"index\":", evaluated, ",\"attempts\":1,\"infeasible\":true}")
                : l)
        << "\n";
    }
  }
  std::vector<evalpb::MissionRecord> trusted;
  std::vector<Progress> seen_c;
  auto c =
      RunNavigation(setup(base + "/c"), &trusted, [&](const Progress& p) { seen_c.push_back(p); });
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->skipped_infeasible(), a->skipped_infeasible() + 1);
  EXPECT_EQ(seen_c.front().resumed, kSkipMissions);
  EXPECT_EQ(trusted.size() + 1, full.size());

  // Reports: results.json carries the count, the table says it.
  ASSERT_TRUE(WriteReports(base + "/a", *a, full).ok());
  evalpb::Results parsed;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadFile(base + "/a/results.json"), &parsed)
          .ok());
  EXPECT_EQ(parsed.skipped_infeasible(), a->skipped_infeasible());
  EXPECT_EQ(parsed.missions(), a->missions());
  const std::string table = ReadFile(base + "/a/table.md");
  EXPECT_NE(table.find(absl::StrCat("skipped ", a->skipped_infeasible(), " infeasible")),
            std::string::npos)
      << table;
  EXPECT_EQ(Lines(ReadFile(base + "/a/missions.csv")).size(), 1 + 2 * full.size());
}

// A forecast source that cannot deliver any cycle (a store gone offline).
class BrokenSource : public sim::ForecastSource {
 public:
  absl::StatusOr<sim::ForecastCycle> CycleIssuedAt(double) override {
    return absl::UnavailableError("forecast store offline");
  }
};

// A run that fails before any mission is journaled leaves no options.json that would pin its
// options on the directory: a corrected rerun there starts instead of being refused.
TEST(Navigation, AFailedStartLeavesNoOptionsBehind) {
  const std::string dir = test::TestTempDir() + "/run";
  std::vector<evalpb::MissionRecord> recs;
  // Refused before anything is written: a region off the grid, a region without far water.
  NavigationRun off = SmallRun(dir);
  off.generation.lon0_deg = -95;
  off.generation.lon1_deg = -90;
  auto r = RunNavigation(off, &recs);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
  EXPECT_NE(r.status().message().find("not inside"), absl::string_view::npos) << r.status();
  EXPECT_FALSE(fs::exists(dir));
  NavigationRun far = SmallRun(dir);
  far.generation.min_land_distance_km = 3000;
  far.options.set_min_land_distance_km(3000);
  EXPECT_EQ(RunNavigation(far, &recs).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_FALSE(fs::exists(dir));
  // Fails in its first mission (the forecasts cannot be read): options.json is removed again,
  // with the empty journal; a directory that existed before is kept.
  fs::create_directories(dir);
  NavigationRun broken = SmallRun(dir);
  broken.missions = 1;
  broken.threads = 1;
  broken.options.set_missions(1);
  broken.forecasts = std::make_shared<BrokenSource>();
  r = RunNavigation(broken, &recs);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable) << r.status();
  EXPECT_FALSE(fs::exists(dir + "/options.json"));
  EXPECT_FALSE(fs::exists(dir + "/journal.jsonl"));
  EXPECT_TRUE(fs::exists(dir));
  // A different run on the same directory now starts (every mission skipped: a 5 degree target
  // is never 2 radii from a start within these leads, so no mission is solved).
  NavigationRun other = SmallRun(dir);
  other.missions = 2;
  other.options.set_missions(2);
  other.generation.target_radius_deg = 5;
  other.generation.max_attempts = 3;
  other.options.set_target_radius_deg(5);
  auto ok = RunNavigation(other, &recs);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->skipped_infeasible(), 2);
  EXPECT_EQ(ok->missions(), 0);
  EXPECT_TRUE(recs.empty());
  EXPECT_TRUE(fs::exists(dir + "/options.json"));
}

// Hand-made records with known ratios: TTR 10 h over arrivals of 10, 8 and 12.5 h (ratios 1,
// 1.25, 0.8), leads 20, 10 and 10 h; naive is 5 % faster on the first, 1 % on the second, and
// fails on the third.
TEST(Navigation, HindsightConsistencyCountsRatiosAndNaiveWins) {
  std::vector<evalpb::MissionRecord> recs(3);
  const double arrival[] = {10, 8, 12.5}, lead[] = {20, 10, 10};
  const double naive[] = {9.5, 7.92, 0};
  for (int i = 0; i < 3; ++i) {
    recs[i].set_hindsight_ttr_hours(10);
    recs[i].set_lead_hours(lead[i]);
    recs[i].mutable_hindsight()->set_status("success");
    recs[i].mutable_hindsight()->set_travel_time_hours(arrival[i]);
    evalpb::ControllerRun* n = recs[i].add_runs();
    n->set_controller("naive");
    n->set_status(i < 2 ? "success" : "timeout");
    n->set_travel_time_hours(naive[i]);
  }
  const evalpb::HindsightConsistency c = HindsightConsistencyOf(recs);
  EXPECT_EQ(c.missions(), 3);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_median(), 1.0);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_min(), 0.8);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_max(), 1.25);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_p90(), 1.0 + 0.8 * 0.25);  // type 7: 1 + 0.8 (1.25 - 1)
  EXPECT_DOUBLE_EQ(c.ttr_over_lead_median(), 1.0);
  EXPECT_DOUBLE_EQ(c.ttr_over_lead_max(), 1.0);
  EXPECT_EQ(c.naive_faster_missions(), 1);
  EXPECT_DOUBLE_EQ(c.naive_faster_fraction(), 1.0 / 3);
  // Without a naive run the fraction is NaN, not 0.
  for (auto& r : recs) r.clear_runs();
  EXPECT_TRUE(std::isnan(HindsightConsistencyOf(recs).naive_faster_fraction()));
}

TEST(Navigation, UnknownControllerIsAnInvalidArgument) {
  NavigationRun run = SmallRun(test::TestTempDir() + "/run");
  run.controllers = {"mtr", "teleport"};
  std::vector<evalpb::MissionRecord> recs;
  auto r = RunNavigation(run, &recs);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hh::eval
