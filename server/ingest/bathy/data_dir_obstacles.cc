#include "server/ingest/bathy/data_dir_obstacles.h"

#include <filesystem>
#include <fstream>

#include "server/ingest/bathy/bathymetry.h"
#include "server/ingest/bathy/coarsen.h"

namespace hh {

namespace fs = std::filesystem;

std::string BathymetryDir(const std::string& data_dir) {
  return (fs::path(data_dir) / "bathymetry").string();
}

std::optional<double> ImportedMinDepthM(const std::string& data_dir) {
  const fs::path dir = BathymetryDir(data_dir);
  std::error_code ec;
  if (!fs::exists(dir / "bathymetry.nc", ec)) return std::nullopt;
  std::ifstream settings(dir / "settings");
  std::string key;
  double min_depth_m = 0;
  if (!(settings >> key >> min_depth_m) || key != "min_depth_m") min_depth_m = kDefaultMinDepthM;
  return min_depth_m;
}

absl::Status ApplyDataDirObstacles(const std::string& data_dir, double min_depth_m,
                                   FlowField* flow) {
  const fs::path dir = BathymetryDir(data_dir);
  const std::optional<double> imported = ImportedMinDepthM(data_dir);
  const bool have_bathy = imported.has_value();
  if (min_depth_m < 0 && have_bathy) min_depth_m = *imported;
  if (min_depth_m < 0) return absl::OkStatus();
  if (!have_bathy) {
    return absl::FailedPreconditionError(
        "--obstacles-min-depth-m needs a bathymetry: run `hitchhike bathymetry import` first");
  }
  auto bathy = ReadBathymetry((dir / "bathymetry.nc").string());
  if (!bathy.ok()) return bathy.status();
  return AddBathymetryObstacles(flow, *bathy, min_depth_m);
}

}  // namespace hh
