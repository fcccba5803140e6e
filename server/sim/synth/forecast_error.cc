#include "server/sim/synth/forecast_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "absl/status/status.h"

namespace hh {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct Cov2 {
  double a = 0, b = 0, c = 0, d = 0;  // [[a, b], [c, d]]
};

Cov2 Mul(const Cov2& x, const Cov2& y) {
  return {x.a * y.a + x.b * y.c, x.a * y.b + x.b * y.d, x.c * y.a + x.d * y.c,
          x.c * y.b + x.d * y.d};
}

bool Inverse(const Cov2& x, Cov2* out) {
  const double det = x.a * x.d - x.b * x.c;
  const double scale = std::max({std::abs(x.a), std::abs(x.d), 1e-300});
  if (!(std::abs(det) > 1e-12 * scale * scale)) return false;
  *out = {x.d / det, -x.b / det, -x.c / det, x.a / det};
  return true;
}

}  // namespace

double VectorCorrelation(const std::vector<double>& u1, const std::vector<double>& v1,
                         const std::vector<double>& u2, const std::vector<double>& v2) {
  const size_t n = u1.size();
  if (n < 3 || v1.size() != n || u2.size() != n || v2.size() != n) return kNan;
  double m[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < n; ++k) {
    m[0] += u1[k];
    m[1] += v1[k];
    m[2] += u2[k];
    m[3] += v2[k];
  }
  for (double& x : m) x /= static_cast<double>(n);
  Cov2 s11, s12, s22;
  for (size_t k = 0; k < n; ++k) {
    const double a = u1[k] - m[0], b = v1[k] - m[1], c = u2[k] - m[2], d = v2[k] - m[3];
    s11.a += a * a;
    s11.b += a * b;
    s11.d += b * b;
    s22.a += c * c;
    s22.b += c * d;
    s22.d += d * d;
    s12.a += a * c;
    s12.b += a * d;
    s12.c += b * c;
    s12.d += b * d;
  }
  s11.c = s11.b;
  s22.c = s22.b;
  const Cov2 s21 = {s12.a, s12.c, s12.b, s12.d};
  Cov2 i11, i22;
  if (!Inverse(s11, &i11) || !Inverse(s22, &i22)) return kNan;
  const Cov2 p = Mul(Mul(i11, s12), Mul(i22, s21));
  return p.a + p.d;
}

absl::StatusOr<std::vector<LeadStats>> ForecastErrorByLead(const FlowField& truth,
                                                           const FlowField& forecast,
                                                           std::optional<double> issue_unix_s) {
  if (forecast.num_times() == 0) return absl::InvalidArgumentError("forecast has no times");
  const double issue = issue_unix_s.value_or(forecast.times_unix_s().front());
  const LonLatGrid& g = forecast.grid();
  // Water nodes of both fields.
  std::vector<size_t> nodes;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      if (forecast.IsLandNode(i, j)) continue;
      if (truth.IsLandAt(g.lon_deg(i), g.lat_deg(j))) continue;
      nodes.push_back(g.index(i, j));
    }
  }
  if (nodes.size() < 3) {
    return absl::InvalidArgumentError("fewer than 3 nodes are water in both truth and forecast");
  }
  std::vector<LeadStats> out;
  std::vector<double> u1, v1, u2, v2;
  for (int k = 0; k < forecast.num_times(); ++k) {
    const double t = forecast.times_unix_s()[k];
    if (!truth.CoversTime(t)) continue;
    u1.clear();
    v1.clear();
    u2.clear();
    v2.clear();
    double sq = 0;
    for (size_t q : nodes) {
      const int i = static_cast<int>(q % g.nlon), j = static_cast<int>(q / g.nlon);
      Velocity w;
      if (!truth.Sample(g.lon_deg(i), g.lat_deg(j), t, &w)) continue;
      const double fu = forecast.u_slice(k)[q], fv = forecast.v_slice(k)[q];
      u1.push_back(w.u_mps);
      v1.push_back(w.v_mps);
      u2.push_back(fu);
      v2.push_back(fv);
      sq += (fu - w.u_mps) * (fu - w.u_mps) + (fv - w.v_mps) * (fv - w.v_mps);
    }
    if (u1.empty()) continue;
    LeadStats s;
    s.lead_h = (t - issue) / 3600.0;
    s.samples = static_cast<int>(u1.size());
    s.rmse_mps = std::sqrt(sq / static_cast<double>(u1.size()));
    s.vector_correlation = VectorCorrelation(u1, v1, u2, v2);
    out.push_back(s);
  }
  if (out.empty()) {
    return absl::InvalidArgumentError("the truth covers none of the forecast times");
  }
  return out;
}

std::vector<LeadStats> AverageByLead(const std::vector<std::vector<LeadStats>>& per_forecast) {
  struct Acc {
    double mse_weighted = 0, rho = 0;
    int samples = 0, count = 0, rho_count = 0;
  };
  std::map<long long, Acc> acc;  // lead in microhours
  for (const std::vector<LeadStats>& f : per_forecast) {
    for (const LeadStats& s : f) {
      Acc& a = acc[std::llround(s.lead_h * 1e6)];
      a.mse_weighted += s.rmse_mps * s.rmse_mps * s.samples;
      a.samples += s.samples;
      ++a.count;
      if (std::isfinite(s.vector_correlation)) {
        a.rho += s.vector_correlation;
        ++a.rho_count;
      }
    }
  }
  std::vector<LeadStats> out;
  for (const auto& [lead, a] : acc) {
    LeadStats s;
    s.lead_h = static_cast<double>(lead) * 1e-6;
    s.samples = a.samples;
    s.rmse_mps = a.samples > 0 ? std::sqrt(a.mse_weighted / a.samples) : kNan;
    s.vector_correlation = a.rho_count > 0 ? a.rho / a.rho_count : kNan;
    out.push_back(s);
  }
  return out;
}

}  // namespace hh
