// Files whose read depends on a reader option, for the reader-option tests (tests/
// ingest_reader_options_test.cc, serving_import_options_test.cc): a curvilinear grid rotated by
// 30 deg carrying 1 m/s east as grid-relative components WITHOUT standard_name or `angle` (read
// only with --vector-frame: grid gives east, east-north gives 30 deg south of east), and the
// direction of its flow as read.
#ifndef HITCHHIKE_TESTS_READER_OPTIONS_FILES_H_
#define HITCHHIKE_TESTS_READER_OPTIONS_FILES_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "server/ingest/reader.h"
#include "tests/ingest_cgrid_files.h"

namespace hh::test {

inline File GridRelativeNoFrameFile(const RotatedGrid& g = RotatedGrid{}) {
  const std::pair<double, double> gc = g.GridComponents(1.0, 0.0);
  return CurvilinearFile(
      2, g.ny, g.nx, [&g](int j, int i) { return g.At(j, i); },
      [gc](int, int, int) { return gc.first; }, [gc](int, int, int) { return gc.second; }, "", "");
}

// The median direction (deg from east) and speed of the water nodes of `f` at step 0; NaN when
// there is no water.
struct ReadDirection {
  double dir_deg = std::nan(""), speed_mps = std::nan("");
  int water = 0;
};
inline ReadDirection DirectionOf(const Forecast& f) {
  std::vector<double> dirs, speeds;
  const LonLatGrid& g = f.flow.grid();
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      if (f.flow.IsLandNode(i, j)) continue;
      dirs.push_back(std::atan2(V(f, 0, i, j), U(f, 0, i, j)) / kDeg);
      speeds.push_back(std::hypot(U(f, 0, i, j), V(f, 0, i, j)));
    }
  }
  ReadDirection r;
  r.water = static_cast<int>(dirs.size());
  if (dirs.empty()) return r;
  std::sort(dirs.begin(), dirs.end());
  std::sort(speeds.begin(), speeds.end());
  r.dir_deg = dirs[dirs.size() / 2];
  r.speed_mps = speeds[speeds.size() / 2];
  return r;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_READER_OPTIONS_FILES_H_
