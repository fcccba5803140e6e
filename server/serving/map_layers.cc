// Map layers (map_layers.h): obstacle boxes and block-averaged currents.
#include "server/serving/map_layers.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace hh::serving {

ObstacleBoxes BoxObstacles(const FlowField& flow, int stride) {
  const LonLatGrid& g = flow.grid();
  const std::vector<uint8_t>& mask = flow.land_mask();
  ObstacleBoxes out;
  out.stride = std::max(1, stride);
  const int s = out.stride;
  for (uint8_t m : mask) out.obstacle_nodes += m != 0;
  const int nx = Blocks(g.nlon, s), ny = Blocks(g.nlat, s);
  auto coarse = [&](int ci, int cj) {
    for (int j = cj * s; j < std::min(g.nlat, (cj + 1) * s); ++j) {
      for (int i = ci * s; i < std::min(g.nlon, (ci + 1) * s); ++i) {
        if (mask[g.index(i, j)] != 0) return true;
      }
    }
    return false;
  };
  const double hx = 0.5 * g.dlon_deg, hy = 0.5 * std::abs(g.dlat_deg);
  auto west = [&](int ci) { return g.lon_deg(ci * s) - hx; };
  auto east = [&](int ci) { return g.lon_deg(std::min(g.nlon - 1, (ci + 1) * s - 1)) + hx; };
  auto row_lat = [&](int cj, bool low) {
    const double a = g.lat_deg(cj * s), b = g.lat_deg(std::min(g.nlat - 1, (cj + 1) * s - 1));
    return low ? std::min(a, b) - hy : std::max(a, b) + hy;
  };
  // Open boxes by their run [ci0, ci1]: extended while the next row has the same run.
  std::map<std::pair<int, int>, LonLatRect> open;
  for (int cj = 0; cj < ny; ++cj) {
    std::map<std::pair<int, int>, LonLatRect> next;
    for (int ci = 0; ci < nx;) {
      if (!coarse(ci, cj)) {
        ++ci;
        continue;
      }
      int end = ci;
      while (end + 1 < nx && coarse(end + 1, cj)) ++end;
      const std::pair<int, int> run{ci, end};
      auto it = open.find(run);
      LonLatRect r;
      if (it != open.end()) {
        r = it->second;
        open.erase(it);
      } else {
        r.west_deg = west(ci);
        r.east_deg = east(end);
        r.south_deg = row_lat(cj, true);
        r.north_deg = row_lat(cj, false);
      }
      r.south_deg = std::min(r.south_deg, row_lat(cj, true));
      r.north_deg = std::max(r.north_deg, row_lat(cj, false));
      next.emplace(run, r);
      ci = end + 1;
    }
    for (auto& [run, r] : open) out.boxes.push_back(r);  // Runs that did not continue.
    open = std::move(next);
  }
  for (auto& [run, r] : open) out.boxes.push_back(r);
  for (LonLatRect& r : out.boxes) {
    r.south_deg = std::max(-90.0, r.south_deg);
    r.north_deg = std::min(90.0, r.north_deg);
  }
  return out;
}

absl::StatusOr<ObstacleBoxes> FitObstacleBoxes(const FlowField& flow, int max_boxes) {
  if (max_boxes < 1) return absl::InvalidArgumentError("max_polygons must be >= 1");
  const int longest = std::max(flow.grid().nlon, flow.grid().nlat);
  for (int s = 1;; s *= 2) {
    ObstacleBoxes b = BoxObstacles(flow, s);
    if (static_cast<int>(b.boxes.size()) <= max_boxes || s >= longest) return b;
  }
}

absl::StatusOr<StridedField> StridedCurrents(const FlowField& flow, double t_unix_s, int stride) {
  if (stride < 1) return absl::InvalidArgumentError("stride must be >= 1");
  if (!std::isfinite(t_unix_s)) return absl::InvalidArgumentError("time must be finite");
  const LonLatGrid& g = flow.grid();
  const int s = stride, nx = Blocks(g.nlon, s), ny = Blocks(g.nlat, s);
  const TimeBracket tb = flow.Bracket(t_unix_s);
  const float* u0 = flow.u_slice(tb.k0);
  const float* u1 = flow.u_slice(tb.k1);
  const float* v0 = flow.v_slice(tb.k0);
  const float* v1 = flow.v_slice(tb.k1);
  const std::vector<uint8_t>& mask = flow.land_mask();
  StridedField out;
  out.stride = s;
  for (int ci = 0; ci < nx; ++ci) {
    const int i0 = ci * s, i1 = std::min(g.nlon, i0 + s);
    out.lon_deg.push_back(0.5 * (g.lon_deg(i0) + g.lon_deg(i1 - 1)));
  }
  for (int cj = 0; cj < ny; ++cj) {
    const int j0 = cj * s, j1 = std::min(g.nlat, j0 + s);
    out.lat_deg.push_back(0.5 * (g.lat_deg(j0) + g.lat_deg(j1 - 1)));
  }
  const size_t n = static_cast<size_t>(nx) * ny;
  out.u_mps.assign(n, 0.0f);
  out.v_mps.assign(n, 0.0f);
  out.land.assign(n, true);
  const double w = tb.w;
  for (int cj = 0; cj < ny; ++cj) {
    for (int ci = 0; ci < nx; ++ci) {
      double su = 0, sv = 0;
      int water = 0;
      for (int j = cj * s; j < std::min(g.nlat, (cj + 1) * s); ++j) {
        for (int i = ci * s; i < std::min(g.nlon, (ci + 1) * s); ++i) {
          const size_t k = g.index(i, j);
          if (mask[k] != 0) continue;
          su += (1 - w) * u0[k] + w * u1[k];
          sv += (1 - w) * v0[k] + w * v1[k];
          ++water;
        }
      }
      const size_t o = static_cast<size_t>(cj) * nx + ci;
      if (water == 0) continue;
      out.land[o] = false;
      out.u_mps[o] = static_cast<float>(su / water);
      out.v_mps[o] = static_cast<float>(sv / water);
      out.max_speed_mps = std::max(out.max_speed_mps, std::hypot(su / water, sv / water));
    }
  }
  return out;
}

}  // namespace hh::serving
