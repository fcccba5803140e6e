#include "server/planning/geo/polygon.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hh {
namespace {

using Ring = std::vector<LonLatPoint>;

// Collinearity and on-segment tolerance, in squared degrees / degrees.
constexpr double kCrossEps = 1e-12;
constexpr double kEdgeEps = 1e-9;

double Cross(const LonLatPoint& o, const LonLatPoint& a, const LonLatPoint& b) {
  return (a.lon_deg - o.lon_deg) * (b.lat_deg - o.lat_deg) -
         (a.lat_deg - o.lat_deg) * (b.lon_deg - o.lon_deg);
}

int Sign(double v) { return v > kCrossEps ? 1 : (v < -kCrossEps ? -1 : 0); }

// p on the closed segment ab (given collinear).
bool WithinBox(const LonLatPoint& p, const LonLatPoint& a, const LonLatPoint& b) {
  return p.lon_deg >= std::min(a.lon_deg, b.lon_deg) - kEdgeEps &&
         p.lon_deg <= std::max(a.lon_deg, b.lon_deg) + kEdgeEps &&
         p.lat_deg >= std::min(a.lat_deg, b.lat_deg) - kEdgeEps &&
         p.lat_deg <= std::max(a.lat_deg, b.lat_deg) + kEdgeEps;
}

bool OnSegment(const LonLatPoint& p, const LonLatPoint& a, const LonLatPoint& b) {
  return Sign(Cross(a, b, p)) == 0 && WithinBox(p, a, b);
}

// The closed segments ab and cd share a point.
bool SegmentsTouch(const LonLatPoint& a, const LonLatPoint& b, const LonLatPoint& c,
                   const LonLatPoint& d) {
  const int d1 = Sign(Cross(c, d, a)), d2 = Sign(Cross(c, d, b));
  const int d3 = Sign(Cross(a, b, c)), d4 = Sign(Cross(a, b, d));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && WithinBox(a, c, d)) || (d2 == 0 && WithinBox(b, c, d)) ||
         (d3 == 0 && WithinBox(c, a, b)) || (d4 == 0 && WithinBox(d, a, b));
}

// 1 strictly inside, 0 on the boundary, -1 outside (even-odd).
int RingSide(const Ring& ring, double lon, double lat) {
  const LonLatPoint p{lon, lat};
  bool inside = false;
  for (size_t k = 0; k + 1 < ring.size(); ++k) {
    const LonLatPoint& a = ring[k];
    const LonLatPoint& b = ring[k + 1];
    if (OnSegment(p, a, b)) return 0;
    if ((a.lat_deg > lat) != (b.lat_deg > lat)) {
      const double x =
          a.lon_deg + (lat - a.lat_deg) * (b.lon_deg - a.lon_deg) / (b.lat_deg - a.lat_deg);
      if (lon < x) inside = !inside;
    }
  }
  return inside ? 1 : -1;
}

struct Bounds {
  double lon_min = INFINITY, lon_max = -INFINITY, lat_min = INFINITY, lat_max = -INFINITY;
};

Bounds BoundsOf(const Ring& ring) {
  Bounds b;
  for (const LonLatPoint& p : ring) {
    b.lon_min = std::min(b.lon_min, p.lon_deg);
    b.lon_max = std::max(b.lon_max, p.lon_deg);
    b.lat_min = std::min(b.lat_min, p.lat_deg);
    b.lat_max = std::max(b.lat_max, p.lat_deg);
  }
  return b;
}

void ShiftLon(Ring* ring, double by_deg) {
  for (LonLatPoint& p : *ring) p.lon_deg += by_deg;
}

absl::Status NormalizeRing(const std::string& name, Ring* ring) {
  if (ring->size() < 4) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: a ring needs at least 4 positions (the first repeated as the last), got %d", name,
        ring->size()));
  }
  for (size_t k = 0; k < ring->size(); ++k) {
    const LonLatPoint& p = (*ring)[k];
    if (!std::isfinite(p.lon_deg) || !std::isfinite(p.lat_deg) || p.lat_deg < -90 ||
        p.lat_deg > 90 || p.lon_deg < -360 || p.lon_deg > 360) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: position %d (%g, %g) must have a finite longitude in [-360, 360] and latitude in "
          "[-90, 90]",
          name, k, p.lon_deg, p.lat_deg));
    }
  }
  const LonLatPoint first = ring->front(), last = ring->back();
  if (first.lon_deg != last.lon_deg || first.lat_deg != last.lat_deg) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s is not closed: its last position (%g, %g) must equal its first (%g, %g)", name,
        last.lon_deg, last.lat_deg, first.lon_deg, first.lat_deg));
  }
  // Antimeridian: every edge takes the short way round.
  for (size_t k = 1; k < ring->size(); ++k) {
    double& lon = (*ring)[k].lon_deg;
    const double prev = (*ring)[k - 1].lon_deg;
    while (lon - prev > 180) lon -= 360;
    while (lon - prev < -180) lon += 360;
  }
  if (std::abs(ring->back().lon_deg - first.lon_deg) > kEdgeEps) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s goes round a pole (its edges, each the short way round, wind through 360 deg of "
        "longitude); split it into rings that do not",
        name));
  }
  ring->back() = ring->front();
  const Ring& r = *ring;
  const size_t edges = r.size() - 1;
  for (size_t k = 0; k < edges; ++k) {
    if (r[k].lon_deg == r[k + 1].lon_deg && r[k].lat_deg == r[k + 1].lat_deg) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: positions %d and %d are the same point", name, k, k + 1));
    }
  }
  // Self-intersection: non-adjacent edges must not touch; adjacent ones meet only at their
  // shared position (no spike folding back along the previous edge).
  std::vector<Bounds> eb(edges);
  for (size_t k = 0; k < edges; ++k) eb[k] = BoundsOf({r[k], r[k + 1]});
  for (size_t a = 0; a < edges; ++a) {
    const size_t next = (a + 1) % edges;
    const LonLatPoint& p = r[a];
    const LonLatPoint& q = r[a + 1];
    const LonLatPoint& s = r[next + 1];
    if (edges > 2 && Sign(Cross(p, q, s)) == 0 &&
        ((s.lon_deg - q.lon_deg) * (p.lon_deg - q.lon_deg) +
         (s.lat_deg - q.lat_deg) * (p.lat_deg - q.lat_deg)) > 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s crosses itself: edges %d and %d fold back on each other at (%g, %g)",
                          name, a, next, q.lon_deg, q.lat_deg));
    }
    for (size_t b = a + 2; b < edges; ++b) {
      if (a == 0 && b == edges - 1) continue;  // adjacent through the closing position
      if (eb[a].lon_max < eb[b].lon_min - kEdgeEps || eb[b].lon_max < eb[a].lon_min - kEdgeEps ||
          eb[a].lat_max < eb[b].lat_min - kEdgeEps || eb[b].lat_max < eb[a].lat_min - kEdgeEps) {
        continue;
      }
      if (SegmentsTouch(r[a], r[a + 1], r[b], r[b + 1])) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s crosses itself: edge %d ((%g, %g) to (%g, %g)) meets edge %d ((%g, %g) to "
            "(%g, %g))",
            name, a, r[a].lon_deg, r[a].lat_deg, r[a + 1].lon_deg, r[a + 1].lat_deg, b,
            r[b].lon_deg, r[b].lat_deg, r[b + 1].lon_deg, r[b + 1].lat_deg));
      }
    }
  }
  return absl::OkStatus();
}

// Marks the nodes whose cells the segment ab meets.
void MarkSegment(const LonLatPoint& a, const LonLatPoint& b, const LonLatGrid& g,
                 std::vector<uint8_t>* mask) {
  const double hx = g.dlon_deg / 2 + kEdgeEps, hy = g.dlat_deg / 2 + kEdgeEps;
  const double y_lo = std::min(a.lat_deg, b.lat_deg), y_hi = std::max(a.lat_deg, b.lat_deg);
  const int j0 = std::max(0, static_cast<int>(std::ceil((y_lo - hy - g.lat0_deg) / g.dlat_deg)));
  const int j1 =
      std::min(g.nlat - 1, static_cast<int>(std::floor((y_hi + hy - g.lat0_deg) / g.dlat_deg)));
  for (int j = j0; j <= j1; ++j) {
    // The part of ab within the row's band [lat - hy, lat + hy].
    const double band_lo = g.lat_deg(j) - hy, band_hi = g.lat_deg(j) + hy;
    double t0 = 0, t1 = 1;
    const double dy = b.lat_deg - a.lat_deg;
    if (dy != 0) {
      double ta = (band_lo - a.lat_deg) / dy, tb = (band_hi - a.lat_deg) / dy;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(0.0, ta);
      t1 = std::min(1.0, tb);
      if (t0 > t1) continue;
    } else if (a.lat_deg < band_lo || a.lat_deg > band_hi) {
      continue;
    }
    const double xa = a.lon_deg + t0 * (b.lon_deg - a.lon_deg);
    const double xb = a.lon_deg + t1 * (b.lon_deg - a.lon_deg);
    const double x_lo = std::min(xa, xb), x_hi = std::max(xa, xb);
    const int i0 = std::max(0, static_cast<int>(std::ceil((x_lo - hx - g.lon0_deg) / g.dlon_deg)));
    const int i1 =
        std::min(g.nlon - 1, static_cast<int>(std::floor((x_hi + hx - g.lon0_deg) / g.dlon_deg)));
    for (int i = i0; i <= i1; ++i) (*mask)[g.index(i, j)] = 1;
  }
}

// Marks the nodes inside the polygon (even-odd over all its rings), row by row.
void MarkInterior(const Polygon& p, const LonLatGrid& g, const Bounds& bb,
                  std::vector<uint8_t>* mask) {
  const int j0 = std::max(0, static_cast<int>(std::ceil((bb.lat_min - g.lat0_deg) / g.dlat_deg)));
  const int j1 =
      std::min(g.nlat - 1, static_cast<int>(std::floor((bb.lat_max - g.lat0_deg) / g.dlat_deg)));
  std::vector<double> xs;
  for (int j = j0; j <= j1; ++j) {
    const double y = g.lat_deg(j);
    xs.clear();
    for (const Ring& ring : p.rings) {
      for (size_t k = 0; k + 1 < ring.size(); ++k) {
        const LonLatPoint& a = ring[k];
        const LonLatPoint& b = ring[k + 1];
        if ((a.lat_deg > y) != (b.lat_deg > y)) {
          xs.push_back(a.lon_deg +
                       (y - a.lat_deg) * (b.lon_deg - a.lon_deg) / (b.lat_deg - a.lat_deg));
        }
      }
    }
    std::sort(xs.begin(), xs.end());
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int i0 =
          std::max(0, static_cast<int>(std::ceil((xs[k] - g.lon0_deg) / g.dlon_deg - 1e-9)));
      const int i1 = std::min(
          g.nlon - 1, static_cast<int>(std::floor((xs[k + 1] - g.lon0_deg) / g.dlon_deg + 1e-9)));
      for (int i = i0; i <= i1; ++i) (*mask)[g.index(i, j)] = 1;
    }
  }
}

}  // namespace

absl::Status NormalizePolygon(const std::string& what, Polygon* polygon) {
  if (polygon->rings.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(what, " has no ring"));
  }
  for (size_t k = 0; k < polygon->rings.size(); ++k) {
    if (absl::Status s = NormalizeRing(absl::StrCat(what, " ring ", k), &polygon->rings[k]);
        !s.ok()) {
      return s;
    }
  }
  Ring& outer = polygon->rings[0];
  const Bounds ob = BoundsOf(outer);
  ShiftLon(&outer, -360.0 * std::floor((ob.lon_min + 180) / 360));
  const Bounds obb = BoundsOf(outer);
  for (size_t k = 1; k < polygon->rings.size(); ++k) {
    Ring& hole = polygon->rings[k];
    const double west = BoundsOf(hole).lon_min;
    ShiftLon(&hole, -360.0 * std::floor((west - obb.lon_min) / 360));
    for (size_t m = 0; m < hole.size(); ++m) {
      if (RingSide(outer, hole[m].lon_deg, hole[m].lat_deg) < 0) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s ring %d: a hole must lie inside the outer ring (ring 0), but its position %d "
            "(%g, %g) is outside",
            what, k, m, hole[m].lon_deg, hole[m].lat_deg));
      }
    }
  }
  return absl::OkStatus();
}

bool PolygonContains(const Polygon& polygon, double lon_deg, double lat_deg) {
  if (polygon.rings.empty()) return false;
  const Bounds bb = BoundsOf(polygon.rings[0]);
  for (double shift : {0.0, 360.0, -360.0, 720.0, -720.0}) {
    const double lon = lon_deg + shift;
    if (lon < bb.lon_min - kEdgeEps || lon > bb.lon_max + kEdgeEps) continue;
    const int outer = RingSide(polygon.rings[0], lon, lat_deg);
    if (outer < 0) continue;
    if (outer == 0) return true;
    bool in_hole = false;
    for (size_t k = 1; k < polygon.rings.size() && !in_hole; ++k) {
      const int side = RingSide(polygon.rings[k], lon, lat_deg);
      if (side == 0) return true;
      in_hole = side > 0;
    }
    if (!in_hole) return true;
  }
  return false;
}

std::vector<uint8_t> RasterisePolygons(const std::vector<Polygon>& polygons,
                                       const LonLatGrid& grid) {
  std::vector<uint8_t> mask(grid.size(), 0);
  const double g_lo = grid.lon0_deg - grid.dlon_deg, g_hi = grid.lon_max_deg() + grid.dlon_deg;
  for (const Polygon& p : polygons) {
    if (p.rings.empty()) continue;
    const Bounds bb = BoundsOf(p.rings[0]);
    for (double shift : {-720.0, -360.0, 0.0, 360.0, 720.0}) {
      if (bb.lon_max + shift < g_lo || bb.lon_min + shift > g_hi) continue;
      Polygon moved = p;
      for (auto& ring : moved.rings) ShiftLon(&ring, shift);
      Bounds mb = bb;
      mb.lon_min += shift;
      mb.lon_max += shift;
      MarkInterior(moved, grid, mb, &mask);
      for (const auto& ring : moved.rings) {
        for (size_t k = 0; k + 1 < ring.size(); ++k) MarkSegment(ring[k], ring[k + 1], grid, &mask);
      }
    }
  }
  return mask;
}

}  // namespace hh
