#include "server/sim/synth/ocean_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "server/sim/synth/random.h"

namespace hh::synth {
namespace {

constexpr double kDayS = 86400.0;
constexpr double kTwoPi = 2 * kPi;
constexpr double kM2PeriodDays = 12.4206 / 24.0;
constexpr double kEarthOmegaPerS = 7.2921e-5;

// Forecast error growth with lead time tau (days): sigma = a + b * tau, all scaled by
// kErrorScale. Unnormalised, seed 1 on 95-85 W, 20-26 N gives a mean RMSE of 0.24 m/s over
// 0-120 h, but seed 7 on the whole Gulf of Mexico 0.37 m/s: synthetic_ocean.cc normalises `s`
// per seed and region (error_normalisation.h).
constexpr double kErrorScale = 2.0;
// Position errors are fractions of the feature's size (eddy radius, jet width). `s` is
// SyntheticOceanOptions::error_scale (1 = calibrated).
double PosErr(double tau, double s) { return s * kErrorScale * (0.08 + 0.12 * tau); }
double AmpErr(double tau, double s) { return s * kErrorScale * (0.08 + 0.06 * tau); }
double RadiusErr(double tau, double s) { return s * kErrorScale * (0.04 + 0.03 * tau); }
double JetPhaseErrRad(double tau, double s) { return s * kErrorScale * (0.08 + 0.10 * tau); }
double JetOffsetErr(double tau, double s) { return s * kErrorScale * (0.08 + 0.12 * tau); }
double JetSpeedErr(double tau, double s) { return s * kErrorScale * (0.04 + 0.03 * tau); }
double OscPhaseErrRad(double tau, double s) { return s * kErrorScale * (0.3 + 0.4 * tau); }
// Weight of the true small-scale noise in a forecast (the rest is the forecast's own noise).
// The noise error's RMS is proportional to sqrt(1 - skill), so scaling it by s maps
// 1 - skill to s^2 (1 - skill) (saturating at skill 0).
double NoiseSkill(double tau, double s) {
  const double skill = std::exp(-tau / 1.5);
  if (s == 1.0) return skill;
  return std::clamp(1.0 - s * s * (1.0 - skill), 0.0, 1.0);
}

double Sech2(double q) {
  const double c = std::cosh(std::min(std::abs(q), 30.0));
  return 1.0 / (c * c);
}

// The jet's centreline cross offset at along-coordinate xi, its slope, for time t (days).
struct JetState {
  double cos_a, sin_a, offset_km, speed_mps, width_km, core_xi_km, core_len_km;
  std::vector<JetMode> modes;
};

JetState MakeJetState(const Jet& jet, const ForecastErrors* e, double tau) {
  JetState s{
      std::cos(jet.angle_rad), std::sin(jet.angle_rad), jet.offset_km, jet.speed_mps, jet.width_km,
      jet.core_xi_km,          jet.core_len_km,         jet.modes};
  if (e != nullptr) {
    const double k = e->error_scale;
    s.offset_km += JetOffsetErr(tau, k) * jet.width_km * e->jet_offset;
    s.speed_mps *= std::max(0.5, 1.0 + JetSpeedErr(tau, k) * e->jet_speed);
    for (size_t m = 0; m < s.modes.size(); ++m) {
      s.modes[m].phase_rad += JetPhaseErrRad(tau, k) * e->jet_phase[m];
      s.modes[m].amp_km *= std::max(0.3, 1.0 + AmpErr(tau, k) * e->jet_amp[m]);
    }
  }
  return s;
}

// Cross-jet distance (km) of point (x, y) at time t_day; slope of the path in *slope.
double JetCross(const JetState& s, double x, double y, double t_day, double* slope) {
  const double xi = x * s.cos_a + y * s.sin_a;
  const double eta = -x * s.sin_a + y * s.cos_a;
  double c = s.offset_km, d = 0;
  for (const JetMode& m : s.modes) {
    const double arg = m.wavenumber_per_km * xi - m.omega_per_day * t_day + m.phase_rad;
    c += m.amp_km * std::sin(arg);
    d += m.amp_km * m.wavenumber_per_km * std::cos(arg);
  }
  if (slope != nullptr) *slope = d;
  return eta - c;
}

// Loop-Current-like: the jet is at full strength over a core segment and weaker elsewhere.
double CoreFactor(const JetState& s, double x, double y) {
  const double d = (x * s.cos_a + y * s.sin_a - s.core_xi_km) / s.core_len_km;
  return 0.1 + 0.9 * std::exp(-0.5 * d * d);
}

double LifeEnvelope(const Eddy& e, double t_day) {
  const double a = (t_day - e.birth_day) / e.life_days;
  if (a <= 0 || a >= 1) return 0;
  const double s = std::sin(kPi * a);
  return s * s;
}

}  // namespace

OceanModel DrawOceanModel(const SyntheticOceanOptions& o, const LonLatGrid& g) {
  Rng rng(MixSeed(o.seed, 0));
  OceanModel m;
  m.lon_c_deg = 0.5 * (g.lon0_deg + g.lon_max_deg());
  m.lat_c_deg = 0.5 * (g.lat0_deg + g.lat_max_deg());
  m.km_per_deg_lat = kEarthRadiusM * kDegToRad / 1000.0;
  m.km_per_deg_lon = m.km_per_deg_lat * std::cos(m.lat_c_deg * kDegToRad);
  m.start_unix_s = o.start_unix_s;
  const double half_x = 0.5 * (g.lon_max_deg() - g.lon0_deg) * m.km_per_deg_lon;
  const double half_y = 0.5 * (g.lat_max_deg() - g.lat0_deg) * m.km_per_deg_lat;

  // Jet: through the middle third of the region, at a random angle, two or three meanders.
  m.jet.angle_rad = rng.Uniform(-0.5, 0.5);
  m.jet.offset_km = rng.Uniform(-0.2, 0.2) * std::min(half_x, half_y);
  m.jet.speed_mps = rng.Uniform(1.45, 1.75);
  m.jet.width_km = rng.Uniform(22, 32);
  m.jet.core_xi_km = rng.Uniform(-0.2, 0.2) * std::min(half_x, 400.0);
  m.jet.core_len_km = rng.Uniform(120, 200);
  const int nmodes = 2 + static_cast<int>(rng.Uniform() * 2);
  double slope_budget = 0.55;
  for (int k = 0; k < nmodes; ++k) {
    JetMode jm;
    const double wavelength_km = rng.Uniform(250, 700);
    jm.wavenumber_per_km = kTwoPi / wavelength_km;
    const double share = k + 1 == nmodes ? 1.0 : rng.Uniform(0.3, 0.6);
    const double slope = slope_budget * share;
    slope_budget -= slope;
    jm.amp_km = std::min(slope / jm.wavenumber_per_km, 90.0);
    jm.omega_per_day = jm.wavenumber_per_km * rng.Uniform(2, 8);  // 2-8 km/day downstream
    jm.phase_rad = rng.Uniform(0, kTwoPi);
    m.jet.modes.push_back(jm);
  }

  // Eddies over the region plus a 300 km margin, born over [start - 90 d, end + horizon].
  const double margin_km = 300;
  const double ex = half_x + margin_km, ey = half_y + margin_km;
  const double t_lo = -90, t_hi = o.days + o.forecast_horizon_days;
  const double mean_life_days = 60;
  const double alive_per_km2 = 1.0 / (260.0 * 260.0);
  const int count =
      static_cast<int>(std::ceil(alive_per_km2 * 4 * ex * ey * (t_hi - t_lo) / mean_life_days));
  for (int k = 0; k < count; ++k) {
    Eddy e;
    e.x0_km = rng.Uniform(-ex, ex);
    e.y0_km = rng.Uniform(-ey, ey);
    e.drift_x_kmpd = -rng.Uniform(2, 6);
    e.drift_y_kmpd = rng.Uniform(-1.5, 1.5);
    e.radius_km = 30 * std::exp(rng.Uniform(0, std::log(5.0)));
    const double speed = 0.2 + 1.3 * std::pow(rng.Uniform(), 3);
    e.peak_mps = rng.Uniform() < 0.5 ? speed : -speed;
    e.life_days = rng.Uniform(30, 90);
    e.birth_day = rng.Uniform(t_lo, t_hi) - 0.5 * e.life_days;
    m.eddies.push_back(e);
  }

  // Small scales: six streamfunction modes, wavelengths 40-150 km, 2-6 cm/s each.
  for (int k = 0; k < 6; ++k) {
    NoiseMode n;
    const double wavelength_km = rng.Uniform(40, 150), dir = rng.Uniform(0, kTwoPi);
    n.kx_per_km = kTwoPi / wavelength_km * std::cos(dir);
    n.ky_per_km = kTwoPi / wavelength_km * std::sin(dir);
    n.omega_per_day = kTwoPi / rng.Uniform(2, 10);
    n.phase_rad = rng.Uniform(0, kTwoPi);
    n.amp_mps = rng.Uniform(0.02, 0.06);
    m.noise.push_back(n);
  }

  const double lat_f = std::max(5.0, std::abs(m.lat_c_deg)) * kDegToRad;
  m.osc.inertial_mps = rng.Uniform(0.04, 0.10);
  m.osc.inertial_omega_per_day =
      2 * kEarthOmegaPerS * std::sin(lat_f) * kDayS * (m.lat_c_deg < 0 ? -1 : 1);
  m.osc.inertial_phase_rad = rng.Uniform(0, kTwoPi);
  m.osc.tide_mps = rng.Uniform(0.02, 0.05);
  m.osc.tide_phase_rad = rng.Uniform(0, kTwoPi);
  return m;
}

ForecastErrors DrawForecastErrors(const OceanModel& model, uint64_t seed, int issue_day) {
  Rng rng(MixSeed(seed, 1000 + static_cast<uint64_t>(issue_day)));
  ForecastErrors e;
  e.issue_day = issue_day;
  for (size_t k = 0; k < model.eddies.size(); ++k) {
    e.eddy_dx.push_back(rng.Normal());
    e.eddy_dy.push_back(rng.Normal());
    e.eddy_amp.push_back(rng.Normal());
    e.eddy_radius.push_back(rng.Normal());
  }
  for (size_t k = 0; k < model.jet.modes.size(); ++k) {
    e.jet_phase.push_back(rng.Normal());
    e.jet_amp.push_back(rng.Normal());
  }
  e.jet_offset = rng.Normal();
  e.jet_speed = rng.Normal();
  e.osc_phase = rng.Normal();
  e.osc_amp = rng.Normal();
  for (const NoiseMode& n : model.noise) {
    NoiseMode f = n;
    const double turn = rng.Uniform(0, kTwoPi);
    f.kx_per_km = n.kx_per_km * std::cos(turn) - n.ky_per_km * std::sin(turn);
    f.ky_per_km = n.kx_per_km * std::sin(turn) + n.ky_per_km * std::cos(turn);
    f.phase_rad = rng.Uniform(0, kTwoPi);
    e.noise.push_back(f);
  }
  return e;
}

std::vector<float> CoastFactor(const LonLatGrid& g, const std::vector<uint8_t>& land,
                               double fade_km) {
  const size_t n = g.size();
  std::vector<float> out(n, 1.0f);
  if (land.size() != n) return out;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(n, kInf);
  using Item = std::pair<double, size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (size_t q = 0; q < n; ++q) {
    if (land[q]) {
      dist[q] = 0;
      queue.push({0.0, q});
    }
  }
  if (queue.empty()) return out;
  // Dijkstra over the 8-neighbour graph with metric steps (a chamfer distance to land).
  const double dy_km = g.dlat_deg * LonLatGrid::north_m_per_deg() / 1000.0;
  while (!queue.empty()) {
    const auto [d, q] = queue.top();
    queue.pop();
    if (d > dist[q]) continue;
    const int i = static_cast<int>(q % g.nlon), j = static_cast<int>(q / g.nlon);
    const double dx_km = g.dlon_deg * g.east_m_per_deg(j) / 1000.0;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int ii = i + di, jj = j + dj;
        if ((di == 0 && dj == 0) || ii < 0 || jj < 0 || ii >= g.nlon || jj >= g.nlat) continue;
        const double step = std::hypot(di * dx_km, dj * dy_km);
        const size_t r = g.index(ii, jj);
        if (d + step < dist[r]) {
          dist[r] = d + step;
          if (dist[r] < fade_km) queue.push({dist[r], r});
        }
      }
    }
  }
  for (size_t q = 0; q < n; ++q) {
    const double a = std::min(1.0, dist[q] / fade_km);
    out[q] = static_cast<float>(land[q] ? 0.0 : a * a * (3 - 2 * a));
  }
  return out;
}

void EvaluateSlice(const OceanModel& m, const ForecastErrors* e, const SynthComponents& comp,
                   const LonLatGrid& g, const std::vector<float>& coast, double t_unix_s,
                   float* u_out, float* v_out) {
  const size_t n = g.size();
  const double t_day = (t_unix_s - m.start_unix_s) / kDayS;
  // Error-free forecasts (scale 0, or a lead inside the error-free window) ARE the truth: take
  // the truth's path so that they are bit-identical to it.
  if (e != nullptr &&
      (e->error_scale == 0 || t_unix_s - m.start_unix_s - e->issue_day * kDayS < e->error_free_s)) {
    e = nullptr;
  }
  // The forecast knows the ocean up to issue + error-free window; errors grow from there.
  const double known_day = e != nullptr ? e->issue_day + e->error_free_s / kDayS : 0.0;
  const double tau = e != nullptr ? std::max(0.0, t_day - known_day) : 0.0;
  std::vector<double> x(g.nlon), y(g.nlat);
  for (int i = 0; i < g.nlon; ++i) x[i] = (g.lon_deg(i) - m.lon_c_deg) * m.km_per_deg_lon;
  for (int j = 0; j < g.nlat; ++j) y[j] = (g.lat_deg(j) - m.lat_c_deg) * m.km_per_deg_lat;
  std::vector<double> u(n, 0.0), v(n, 0.0);
  const JetState jet = MakeJetState(m.jet, e, tau);

  if (comp.jet) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        double slope = 0;
        const double q = JetCross(jet, x[i], y[j], t_day, &slope) / jet.width_km;
        const double along = jet.speed_mps * Sech2(q) * CoreFactor(jet, x[i], y[j]);
        const double ua = along, va = along * slope;  // in the jet frame
        const size_t k = g.index(i, j);
        u[k] += ua * jet.cos_a - va * jet.sin_a;
        v[k] += ua * jet.sin_a + va * jet.cos_a;
      }
    }
  }

  if (comp.eddies) {
    for (size_t k = 0; k < m.eddies.size(); ++k) {
      const Eddy& ed = m.eddies[k];
      // A forecast knows nothing about eddies born after its issue time (+ error-free window).
      if (e != nullptr && ed.birth_day > known_day) continue;
      double amp = LifeEnvelope(ed, t_day);
      if (amp <= 0) continue;
      double cx = ed.x0_km + ed.drift_x_kmpd * (t_day - ed.birth_day);
      double cy = ed.y0_km + ed.drift_y_kmpd * (t_day - ed.birth_day);
      double radius = ed.radius_km;
      if (e != nullptr) {
        cx += PosErr(tau, e->error_scale) * ed.radius_km * e->eddy_dx[k];
        cy += PosErr(tau, e->error_scale) * ed.radius_km * e->eddy_dy[k];
        amp *= std::max(0.2, 1.0 + AmpErr(tau, e->error_scale) * e->eddy_amp[k]);
        radius *= std::max(0.5, 1.0 + RadiusErr(tau, e->error_scale) * e->eddy_radius[k]);
      }
      // Eddies are weaker inside the jet (they are shed from it, not riding on it).
      const double jq = JetCross(jet, cx, cy, t_day, nullptr) / (jet.width_km + radius);
      amp *= 1.0 - 0.8 * Sech2(jq);
      // Gaussian streamfunction: speed(r) = peak * (r/R) * exp(1/2 - r^2/2R^2), peak at r = R,
      // so u = -peak * (dy/R) * exp(1/2 - r^2/2R^2) and v = peak * (dx/R) * exp(...).
      const double scale = ed.peak_mps * amp * std::exp(0.5) / radius;
      const double reach_km = 3.5 * radius;
      const int i0 = std::max(
          0, static_cast<int>(std::floor(
                 ((cx - reach_km) / m.km_per_deg_lon + m.lon_c_deg - g.lon0_deg) / g.dlon_deg)));
      const int i1 = std::min(
          g.nlon - 1,
          static_cast<int>(std::ceil(
              ((cx + reach_km) / m.km_per_deg_lon + m.lon_c_deg - g.lon0_deg) / g.dlon_deg)));
      const int j0 = std::max(
          0, static_cast<int>(std::floor(
                 ((cy - reach_km) / m.km_per_deg_lat + m.lat_c_deg - g.lat0_deg) / g.dlat_deg)));
      const int j1 = std::min(
          g.nlat - 1,
          static_cast<int>(std::ceil(
              ((cy + reach_km) / m.km_per_deg_lat + m.lat_c_deg - g.lat0_deg) / g.dlat_deg)));
      const double inv_2r2 = 1.0 / (2 * radius * radius);
      for (int j = j0; j <= j1; ++j) {
        const double dy = y[j] - cy;
        for (int i = i0; i <= i1; ++i) {
          const double dx = x[i] - cx;
          const double r2 = dx * dx + dy * dy;
          if (r2 > reach_km * reach_km) continue;
          const double s = scale * std::exp(-r2 * inv_2r2);
          const size_t q = g.index(i, j);
          u[q] += -s * dy;  // u = -dpsi/dy
          v[q] += s * dx;   // v = dpsi/dx
        }
      }
    }
  }

  if (comp.noise) {
    const double skill = e != nullptr ? NoiseSkill(tau, e->error_scale) : 1.0;
    const double own = std::sqrt(std::max(0.0, 1 - skill * skill));
    auto add_modes = [&](const std::vector<NoiseMode>& modes, double weight) {
      if (weight <= 0) return;
      for (const NoiseMode& nm : modes) {
        const double kk = std::hypot(nm.kx_per_km, nm.ky_per_km);
        const double cu = -weight * nm.amp_mps * nm.ky_per_km / kk;
        const double cv = weight * nm.amp_mps * nm.kx_per_km / kk;
        for (int j = 0; j < g.nlat; ++j) {
          for (int i = 0; i < g.nlon; ++i) {
            const double c = std::cos(nm.kx_per_km * x[i] + nm.ky_per_km * y[j] -
                                      nm.omega_per_day * t_day + nm.phase_rad);
            const size_t q = g.index(i, j);
            u[q] += cu * c;
            v[q] += cv * c;
          }
        }
      }
    };
    add_modes(m.noise, skill);
    if (e != nullptr) add_modes(e->noise, own);
  }

  if (comp.oscillations) {
    double phase = m.osc.inertial_phase_rad, amp = m.osc.inertial_mps;
    double tide_phase = m.osc.tide_phase_rad;
    if (e != nullptr) {
      phase += OscPhaseErrRad(tau, e->error_scale) * e->osc_phase;
      tide_phase += 0.2 * OscPhaseErrRad(tau, e->error_scale) * e->osc_phase;
      amp *= std::max(0.0, 1.0 + AmpErr(tau, e->error_scale) * e->osc_amp);
    }
    // Inertial: clockwise in the northern hemisphere. M2: a 2:1 tidal ellipse.
    const double arg = m.osc.inertial_omega_per_day * t_day + phase;
    const double targ = kTwoPi * t_day / kM2PeriodDays + tide_phase;
    const double du = amp * std::cos(arg) + m.osc.tide_mps * std::cos(targ);
    const double dv = -amp * std::sin(arg) + 0.5 * m.osc.tide_mps * std::sin(targ);
    for (size_t q = 0; q < n; ++q) {
      u[q] += du;
      v[q] += dv;
    }
  }

  for (size_t q = 0; q < n; ++q) {
    const double c = coast.empty() ? 1.0 : coast[q];
    u_out[q] = static_cast<float>(u[q] * c);
    v_out[q] = static_cast<float>(v[q] * c);
  }
}

}  // namespace hh::synth
