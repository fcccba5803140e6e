#include "server/serving/contours.h"

#include <cmath>

namespace hh::serving {
namespace {

using google::protobuf::ListValue;

struct Pt {
  double lon, lat;
};

double Wrap(double lon) {
  double x = std::fmod(lon + 180.0, 360.0);
  if (x < 0) x += 360.0;
  return x - 180.0;
}

void AddLine(ListValue* lines, Pt a, Pt b) {
  auto add = [lines](Pt p, Pt q) {
    ListValue* line = lines->add_values()->mutable_list_value();
    for (Pt r : {p, q}) {
      ListValue* c = line->add_values()->mutable_list_value();
      c->add_values()->set_number_value(r.lon);
      c->add_values()->set_number_value(r.lat);
    }
  };
  const double wa = Wrap(a.lon), wb = Wrap(b.lon);
  if (std::abs(wa - wb) <= 180.0) {
    add({wa, a.lat}, {wb, b.lat});
    return;
  }
  // Crosses the antimeridian: split where the (unwrapped) segment meets it.
  const double ua = wa, ub = wb + (wb < wa ? 360.0 : -360.0);
  const double edge = ub > ua ? 180.0 : -180.0;
  const double f = (edge - ua) / (ub - ua);
  const double lat = a.lat + f * (b.lat - a.lat);
  add({wa, a.lat}, {edge, lat});
  add({-edge, lat}, {wb, b.lat});
}

}  // namespace

void AddContourSegments(const LonLatGrid& g, const std::vector<double>& field, double level,
                        ListValue* lines) {
  for (int j = 0; j + 1 < g.nlat; ++j) {
    for (int i = 0; i + 1 < g.nlon; ++i) {
      // Corners counter-clockwise from (i, j): a=(i,j) b=(i+1,j) c=(i+1,j+1) d=(i,j+1).
      const double va = field[g.index(i, j)], vb = field[g.index(i + 1, j)];
      const double vc = field[g.index(i + 1, j + 1)], vd = field[g.index(i, j + 1)];
      if (std::isnan(va) || std::isnan(vb) || std::isnan(vc) || std::isnan(vd)) continue;
      const int code = (va > level) | (vb > level) << 1 | (vc > level) << 2 | (vd > level) << 3;
      if (code == 0 || code == 15) continue;
      const double x0 = g.lon_deg(i), x1 = g.lon_deg(i + 1);
      const double y0 = g.lat_deg(j), y1 = g.lat_deg(j + 1);
      auto lerp = [level](double p, double q) { return (level - p) / (q - p); };
      const Pt ab{x0 + lerp(va, vb) * (x1 - x0), y0};
      const Pt bc{x1, y0 + lerp(vb, vc) * (y1 - y0)};
      const Pt dc{x0 + lerp(vd, vc) * (x1 - x0), y1};
      const Pt ad{x0, y0 + lerp(va, vd) * (y1 - y0)};
      switch (code) {
        case 1:
        case 14:
          AddLine(lines, ad, ab);
          break;
        case 2:
        case 13:
          AddLine(lines, ab, bc);
          break;
        case 3:
        case 12:
          AddLine(lines, ad, bc);
          break;
        case 4:
        case 11:
          AddLine(lines, bc, dc);
          break;
        case 6:
        case 9:
          AddLine(lines, ab, dc);
          break;
        case 7:
        case 8:
          AddLine(lines, ad, dc);
          break;
        case 5:
        case 10: {
          // Saddle: the centre value decides which corners connect.
          const bool centre_above = (va + vb + vc + vd) / 4 > level;
          if ((code == 5) == centre_above) {
            AddLine(lines, ad, dc);
            AddLine(lines, ab, bc);
          } else {
            AddLine(lines, ad, ab);
            AddLine(lines, bc, dc);
          }
          break;
        }
      }
    }
  }
}

}  // namespace hh::serving
