#include "server/planning/flow/scalar_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"

namespace hh {

absl::StatusOr<ScalarField> ScalarField::Create(LonLatGrid grid, std::vector<double> times,
                                                std::vector<float> values, std::string name,
                                                std::string units, std::string source_id) {
  if (times.empty()) return absl::InvalidArgumentError(name + ": no time slices");
  for (size_t k = 1; k < times.size(); ++k) {
    if (!(times[k] > times[k - 1])) {
      return absl::InvalidArgumentError(name + ": times must be strictly increasing");
    }
  }
  if (values.size() != times.size() * grid.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %d values for %d times of %d nodes", name, values.size(), times.size(), grid.size()));
  }
  ScalarField f;
  f.grid_ = grid;
  f.times_ = std::move(times);
  f.values_ = std::move(values);
  f.name_ = std::move(name);
  f.units_ = std::move(units);
  f.source_id_ = std::move(source_id);
  return f;
}

double ScalarField::valid_fraction() const {
  if (grid_.size() == 0) return 0;
  size_t n = 0;
  for (size_t c = 0; c < grid_.size(); ++c) n += std::isfinite(values_[c]) ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(grid_.size());
}

TimeBracket ScalarField::Bracket(double t) const {
  TimeBracket b;
  const int n = num_times();
  if (n <= 1 || t <= times_.front()) return b;
  if (t >= times_.back()) {
    b.k0 = b.k1 = n - 1;
    return b;
  }
  const int k1 =
      static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin());
  b.k0 = k1 - 1;
  b.k1 = k1;
  b.w = (t - times_[b.k0]) / (times_[b.k1] - times_[b.k0]);
  return b;
}

double ScalarField::SampleSlice(int k, double lon, double lat) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!grid_.Contains(lon, lat)) return nan;
  const double x = std::clamp(grid_.FracLon(lon), 0.0, grid_.nlon - 1.0);
  const double y = std::clamp(grid_.FracLat(lat), 0.0, grid_.nlat - 1.0);
  const int i0 = std::min(static_cast<int>(x), std::max(grid_.nlon - 2, 0));
  const int j0 = std::min(static_cast<int>(y), std::max(grid_.nlat - 2, 0));
  const int i1 = std::min(i0 + 1, grid_.nlon - 1), j1 = std::min(j0 + 1, grid_.nlat - 1);
  const double fx = x - i0, fy = y - j0;
  const float* s = slice(k);
  double sum = 0, wsum = 0;
  const struct {
    int i, j;
    double w;
  } corners[] = {{i0, j0, (1 - fx) * (1 - fy)},
                 {i1, j0, fx * (1 - fy)},
                 {i0, j1, (1 - fx) * fy},
                 {i1, j1, fx * fy}};
  for (const auto& c : corners) {
    const float v = s[grid_.index(c.i, c.j)];
    if (!std::isfinite(v) || c.w <= 0) continue;
    sum += c.w * v;
    wsum += c.w;
  }
  if (wsum <= 0) {
    // The point sits on a node or an edge whose weighted corners have no data; nearest corner.
    const float v =
        s[grid_.index(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)))];
    return std::isfinite(v) ? v : nan;
  }
  return sum / wsum;
}

double ScalarField::Sample(double lon, double lat, double t) const {
  const TimeBracket b = Bracket(t);
  const double a = SampleSlice(b.k0, lon, lat);
  if (b.k1 == b.k0 || b.w == 0) return a;
  const double c = SampleSlice(b.k1, lon, lat);
  if (!std::isfinite(a)) return b.w >= 0.5 ? c : a;
  if (!std::isfinite(c)) return b.w < 0.5 ? a : c;
  return (1 - b.w) * a + b.w * c;
}

absl::StatusOr<ScalarField> RegridScalar(const ScalarField& src, const LonLatGrid& dst) {
  std::vector<float> out(dst.size() * src.num_times());
  for (int k = 0; k < src.num_times(); ++k) {
    float* o = out.data() + k * dst.size();
    for (int j = 0; j < dst.nlat; ++j) {
      for (int i = 0; i < dst.nlon; ++i) {
        o[dst.index(i, j)] = static_cast<float>(src.SampleSlice(k, dst.lon_deg(i), dst.lat_deg(j)));
      }
    }
  }
  return ScalarField::Create(dst, src.times_unix_s(), std::move(out), src.name(), src.units(),
                             src.source_id());
}

}  // namespace hh
