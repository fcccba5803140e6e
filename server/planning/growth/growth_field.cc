#include "server/planning/growth/growth_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "absl/strings/str_format.h"
#include "server/planning/growth/climatology.h"
#include "server/planning/growth/solar.h"

namespace hh::growth {
namespace {

constexpr int kLightTableSize = 4097;
constexpr int kDailyMeanSamples = 288;  // every 5 min of hour angle

// The input resampled onto the planning grid (shared, not copied, when it already is on it).
absl::StatusOr<std::shared_ptr<const ScalarField>> OnGrid(const ScalarField& f,
                                                          const LonLatGrid& grid) {
  if (f.grid().SameNodes(grid)) return std::make_shared<const ScalarField>(f);
  absl::StatusOr<ScalarField> r = RegridScalar(f, grid);
  if (!r.ok()) return r.status();
  return std::make_shared<const ScalarField>(std::move(*r));
}

double At(const ScalarField& f, size_t c, double t) {
  const TimeBracket b = f.Bracket(t);
  const double a = f.slice(b.k0)[c];
  if (b.k1 == b.k0 || b.w == 0) return a;
  const double z = f.slice(b.k1)[c];
  if (!std::isfinite(a)) return b.w >= 0.5 ? z : a;
  if (!std::isfinite(z)) return b.w < 0.5 ? a : z;
  return (1 - b.w) * a + b.w * z;
}

}  // namespace

absl::StatusOr<std::shared_ptr<const GrowthField>> GrowthField::Build(const LonLatGrid& grid,
                                                                      const GrowthInputs& in,
                                                                      const GrowthFieldOptions& o) {
  if (absl::Status s = ValidateSpecies(o.species); !s.ok()) return s;
  if (in.temperature_c == nullptr) {
    return absl::InvalidArgumentError("growth field: a temperature field (thetao) is required");
  }
  if (!(o.t_end_unix_s > o.t_start_unix_s)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("growth field: the span must be positive (t_start %.0f, t_end %.0f)",
                        o.t_start_unix_s, o.t_end_unix_s));
  }
  if (!o.land.empty() && o.land.size() != grid.size()) {
    return absl::InvalidArgumentError("growth field: the land mask does not match the grid");
  }
  const bool have_no3 = in.nitrate_mmolpm3 != nullptr, have_po4 = in.phosphate_mmolpm3 != nullptr;
  if ((!have_no3 || !have_po4) && !o.allow_climatology) {
    return absl::FailedPreconditionError(
        absl::StrFormat("growth field: no %s field and the nutrient climatology is not allowed",
                        !have_no3 && !have_po4 ? "nitrate (no3) or phosphate (po4)"
                        : !have_no3            ? "nitrate (no3)"
                                               : "phosphate (po4)"));
  }
  std::shared_ptr<GrowthField> g(new GrowthField());
  g->grid_ = grid;
  g->species_ = o.species;
  g->light_ = o.light;
  g->land_ = o.land.empty() ? std::vector<uint8_t>(grid.size(), 0) : o.land;

  absl::StatusOr<std::shared_ptr<const ScalarField>> temp = OnGrid(*in.temperature_c, grid);
  if (!temp.ok()) return temp.status();
  std::shared_ptr<const ScalarField> no3, po4;
  if (have_no3) {
    auto r = OnGrid(*in.nitrate_mmolpm3, grid);
    if (!r.ok()) return r.status();
    no3 = *r;
  }
  if (have_po4) {
    auto r = OnGrid(*in.phosphate_mmolpm3, grid);
    if (!r.ok()) return r.status();
    po4 = *r;
  }
  if (in.irradiance_wpm2 != nullptr) {
    auto r = OnGrid(*in.irradiance_wpm2, grid);
    if (!r.ok()) return r.status();
    g->irradiance_ = *r;
    for (int k = 0; k < g->irradiance_->num_times(); ++k) {
      const float* v = g->irradiance_->slice(k);
      for (size_t c = 0; c < grid.size(); ++c) {
        if (g->land_[c] || std::isfinite(v[c])) continue;
        const int i = static_cast<int>(c % grid.nlon), j = static_cast<int>(c / grid.nlon);
        return absl::FailedPreconditionError(absl::StrFormat(
            "growth field: irradiance '%s' has no data at water node (%.4f, %.4f), time %.0f",
            in.irradiance_wpm2->source_id(), grid.lon_deg(i), grid.lat_deg(j),
            g->irradiance_->times_unix_s()[k]));
      }
    }
  }

  // Slow times: the span's ends and every input time strictly inside it.
  std::vector<double> times = {o.t_start_unix_s, o.t_end_unix_s};
  bool all_steady = (*temp)->steady();
  for (const ScalarField* f : {temp->get(), no3.get(), po4.get()}) {
    if (f == nullptr) continue;
    all_steady = all_steady && f->steady();
    for (double t : f->times_unix_s()) {
      if (t > o.t_start_unix_s && t < o.t_end_unix_s) times.push_back(t);
    }
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  if (all_steady) times = {o.t_start_unix_s};
  g->times_ = times;
  g->t_start_ = o.t_start_unix_s;
  g->t_end_ = o.t_end_unix_s;

  const size_t n = grid.size(), nt = times.size();
  g->gain_.assign(n * nt, 0.0f);
  g->resp_.assign(n * nt, 0.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  size_t filled = 0;
  for (size_t k = 0; k < nt; ++k) {
    float* gain = g->gain_.data() + k * n;
    float* resp = g->resp_.data() + k * n;
    for (int j = 0; j < grid.nlat; ++j) {
      const double lat = grid.lat_deg(j);
      for (int i = 0; i < grid.nlon; ++i) {
        const size_t c = grid.index(i, j);
        if (g->land_[c]) continue;
        const double tc = At(**temp, c, times[k]);
        const double n3 = no3 ? At(*no3, c, times[k]) : ClimatologyNitrateMmolPm3(lat);
        const double p4 = po4 ? At(*po4, c, times[k]) : ClimatologyPhosphateMmolPm3(lat);
        if (!std::isfinite(tc) || !std::isfinite(n3) || !std::isfinite(p4)) {
          gain[c] = resp[c] = nan;
          continue;
        }
        gain[c] = static_cast<float>(o.species.mu_max_per_day * TemperatureFactor(o.species, tc) *
                                     NutrientFactor(o.species, n3, p4));
        resp[c] = static_cast<float>(RespirationPerDay(o.species, tc));
      }
    }
    // Water nodes without data (a product's coast differs from the currents'): the mean of the
    // neighbours with data, growing one ring per pass.
    for (int pass = 0; pass < o.fill_cells; ++pass) {
      std::vector<std::pair<size_t, std::pair<float, float>>> updates;
      for (int j = 0; j < grid.nlat; ++j) {
        for (int i = 0; i < grid.nlon; ++i) {
          const size_t c = grid.index(i, j);
          if (g->land_[c] || std::isfinite(gain[c])) continue;
          double sg = 0, sr = 0;
          int cnt = 0;
          for (int dj = -1; dj <= 1; ++dj) {
            for (int di = -1; di <= 1; ++di) {
              const int ii = i + di, jj = j + dj;
              if (ii < 0 || jj < 0 || ii >= grid.nlon || jj >= grid.nlat) continue;
              const size_t q = grid.index(ii, jj);
              if (g->land_[q] || !std::isfinite(gain[q])) continue;
              sg += gain[q];
              sr += resp[q];
              ++cnt;
            }
          }
          if (cnt > 0)
            updates.push_back({c, {static_cast<float>(sg / cnt), static_cast<float>(sr / cnt)}});
        }
      }
      if (updates.empty()) break;
      for (const auto& [c, v] : updates) {
        gain[c] = v.first;
        resp[c] = v.second;
      }
      if (k == 0) filled += updates.size();
    }
    for (int j = 0; j < grid.nlat; ++j) {
      for (int i = 0; i < grid.nlon; ++i) {
        const size_t c = grid.index(i, j);
        if (g->land_[c] || std::isfinite(gain[c])) continue;
        return absl::FailedPreconditionError(absl::StrFormat(
            "growth field: water node (%.4f, %.4f) has no temperature or nutrient data at %.0f "
            "within %d cells (temperature from '%s' covers lon %.3f..%.3f, lat %.3f..%.3f)",
            grid.lon_deg(i), grid.lat_deg(j), times[k], o.fill_cells, in.temperature_c->source_id(),
            in.temperature_c->grid().lon0_deg, in.temperature_c->grid().lon_max_deg(),
            in.temperature_c->grid().lat0_deg, in.temperature_c->grid().lat_max_deg()));
      }
    }
  }

  g->sin_lat_.resize(grid.nlat);
  g->cos_lat_.resize(grid.nlat);
  for (int j = 0; j < grid.nlat; ++j) {
    g->sin_lat_[j] = std::sin(grid.lat_deg(j) * kDegToRad);
    g->cos_lat_[j] = std::cos(grid.lat_deg(j) * kDegToRad);
  }
  g->cos_day_.resize(kDailyMeanSamples);
  for (int q = 0; q < kDailyMeanSamples; ++q) {
    g->cos_day_[q] = std::cos((q + 0.5) * 2 * kPi / kDailyMeanSamples);
  }
  g->light_table_.resize(kLightTableSize);
  for (int k = 0; k < kLightTableSize; ++k) {
    const double s = static_cast<double>(k) / (kLightTableSize - 1);
    g->light_table_[k] = LightFactor(o.species, ClearSkyIrradianceFromSin(s));
  }

  GrowthProvenance& p = g->provenance_;
  p.species = o.species.name;
  p.temperature = in.temperature_c->source_id().empty() ? "thetao" : in.temperature_c->source_id();
  p.nitrate = have_no3 ? in.nitrate_mmolpm3->source_id() : kNutrientClimatologyName;
  p.phosphate = have_po4 ? in.phosphate_mmolpm3->source_id() : kNutrientClimatologyName;
  p.nutrients_from_climatology = !have_no3 || !have_po4;
  p.light = g->irradiance_ ? "irradiance field '" + g->irradiance_->source_id() + "'"
            : o.light == LightModel::kClearSky ? "clear sky (solar position, hourly)"
                                               : "clear sky, daily mean";
  p.filled_nodes = filled;
  p.slow_times = static_cast<int>(nt);
  g->self_ = g;
  return std::shared_ptr<const GrowthField>(g);
}

size_t GrowthField::bytes() const {
  return (gain_.size() + resp_.size()) * sizeof(float) + land_.size() +
         (irradiance_ ? irradiance_->num_times() * grid_.size() * sizeof(float) : 0);
}

double GrowthField::max_step_s() const {
  constexpr double kDiurnalStepS = 900;
  if (irradiance_) {
    const std::vector<double>& t = irradiance_->times_unix_s();
    for (size_t k = 1; k < t.size(); ++k) {
      if (t[k] - t[k - 1] < kSecondsPerDay - 1) return kDiurnalStepS;
    }
    return 0;
  }
  return light_ == LightModel::kClearSky ? kDiurnalStepS : 0;
}

double GrowthField::FastLight(double s) const {
  if (!(s > 0)) return light_table_[0];
  const double x = std::min(s, 1.0) * (kLightTableSize - 1);
  const int k = std::min(static_cast<int>(x), kLightTableSize - 2);
  const double w = x - k;
  return (1 - w) * light_table_[k] + w * light_table_[k + 1];
}

void GrowthField::FillRows(double t, int j0, int j1, double* l) const {
  const size_t n = grid_.size();
  // Slow factors: bracket on the slow axis.
  int k0 = 0, k1 = 0;
  double w = 0;
  if (times_.size() > 1 && t > times_.front()) {
    if (t >= times_.back()) {
      k0 = k1 = static_cast<int>(times_.size()) - 1;
    } else {
      k1 = static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin());
      k0 = k1 - 1;
      w = (t - times_[k0]) / (times_[k1] - times_[k0]);
    }
  }
  const float *g0 = gain_.data() + k0 * n, *g1 = gain_.data() + k1 * n;
  const float *r0 = resp_.data() + k0 * n, *r1 = resp_.data() + k1 * n;
  const SolarTerms sun = SolarTermsAt(t);
  const double sd = std::sin(sun.declination_deg * kDegToRad);
  const double cd = std::cos(sun.declination_deg * kDegToRad);
  std::vector<double> cos_h;
  if (!irradiance_ && light_ == LightModel::kClearSky) {
    cos_h.resize(grid_.nlon);
    for (int i = 0; i < grid_.nlon; ++i) {
      cos_h[i] = std::cos(HourAngleDeg(sun, grid_.lon_deg(i)) * kDegToRad);
    }
  }
  constexpr double kPerS = 1.0 / kSecondsPerDay;
  for (int j = j0; j < j1; ++j) {
    const size_t row = grid_.index(0, j);
    double daily = 0;
    if (!irradiance_ && light_ == LightModel::kClearSkyDailyMean) {
      for (int q = 0; q < kDailyMeanSamples; ++q) {
        daily += FastLight(sin_lat_[j] * sd + cos_lat_[j] * cd * cos_day_[q]);
      }
      daily /= kDailyMeanSamples;
    }
    for (int i = 0; i < grid_.nlon; ++i) {
      const size_t c = row + i;
      if (land_[c]) {
        l[c] = 0;
        continue;
      }
      double fi;
      if (irradiance_) {
        fi = LightFactor(species_, std::max(0.0, At(*irradiance_, c, t)));
      } else if (light_ == LightModel::kClearSky) {
        fi = FastLight(sin_lat_[j] * sd + cos_lat_[j] * cd * cos_h[i]);
      } else {
        fi = daily;
      }
      const double gain = (1 - w) * g0[c] + w * g1[c];
      const double resp = (1 - w) * r0[c] + w * r1[c];
      l[c] = (gain * fi - resp) * kPerS;
    }
  }
}

void GrowthField::FillPerSecond(double t, double* l, ThreadPool* pool) const {
  if (pool == nullptr || pool->num_threads() <= 1) {
    FillRows(t, 0, grid_.nlat, l);
    return;
  }
  pool->ParallelFor(grid_.nlat, [&](int jb, int je) { FillRows(t, jb, je, l); });
}

double GrowthField::LightFactorAt(double lon, double lat, double t) const {
  if (irradiance_) return LightFactor(species_, std::max(0.0, irradiance_->Sample(lon, lat, t)));
  const SolarTerms sun = SolarTermsAt(t);
  if (light_ == LightModel::kClearSky) {
    return FastLight(SinElevation(lat, sun.declination_deg, HourAngleDeg(sun, lon)));
  }
  const double sl = std::sin(lat * kDegToRad), cl = std::cos(lat * kDegToRad);
  const double sd = std::sin(sun.declination_deg * kDegToRad);
  const double cd = std::cos(sun.declination_deg * kDegToRad);
  double daily = 0;
  for (int q = 0; q < kDailyMeanSamples; ++q) daily += FastLight(sl * sd + cl * cd * cos_day_[q]);
  return daily / kDailyMeanSamples;
}

double GrowthField::NgrPerDayAtNode(int i, int j, double t) const {
  // One row through FillRows keeps the node and the field's arithmetic identical.
  std::vector<double> l(grid_.size());
  FillRows(t, j, j + 1, l.data());
  return l[grid_.index(i, j)] * kSecondsPerDay;
}

double GrowthField::NgrPerDayAt(double lon, double lat, double t) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!grid_.Contains(lon, lat)) return nan;
  const double x = std::clamp(grid_.FracLon(lon), 0.0, grid_.nlon - 1.0);
  const double y = std::clamp(grid_.FracLat(lat), 0.0, grid_.nlat - 1.0);
  const int i0 = std::min(static_cast<int>(x), std::max(grid_.nlon - 2, 0));
  const int j0 = std::min(static_cast<int>(y), std::max(grid_.nlat - 2, 0));
  const double fx = x - i0, fy = y - j0;
  const size_t n = grid_.size();
  int k0 = 0, k1 = 0;
  double w = 0;
  if (times_.size() > 1 && t > times_.front()) {
    if (t >= times_.back()) {
      k0 = k1 = static_cast<int>(times_.size()) - 1;
    } else {
      k1 = static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin());
      k0 = k1 - 1;
      w = (t - times_[k0]) / (times_[k1] - times_[k0]);
    }
  }
  double gain = 0, resp = 0, wsum = 0;
  for (int dj = 0; dj <= 1; ++dj) {
    for (int di = 0; di <= 1; ++di) {
      const int i = std::min(i0 + di, grid_.nlon - 1), j = std::min(j0 + dj, grid_.nlat - 1);
      const double cw = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
      const size_t c = grid_.index(i, j);
      if (land_[c] || cw <= 0) continue;
      gain += cw * ((1 - w) * gain_[k0 * n + c] + w * gain_[k1 * n + c]);
      resp += cw * ((1 - w) * resp_[k0 * n + c] + w * resp_[k1 * n + c]);
      wsum += cw;
    }
  }
  if (wsum <= 0) {
    const size_t c =
        grid_.index(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
    if (land_[c]) return nan;
    gain = (1 - w) * gain_[k0 * n + c] + w * gain_[k1 * n + c];
    resp = (1 - w) * resp_[k0 * n + c] + w * resp_[k1 * n + c];
    wsum = 1;
  }
  return (gain / wsum) * LightFactorAt(lon, lat, t) - resp / wsum;
}

std::function<void(double, double*)> GrowthField::RunningCost(int threads) const {
  std::shared_ptr<const GrowthField> me = self();
  if (threads <= 1) return [me](double t, double* l) { me->FillPerSecond(t, l); };
  // The pool runs one ParallelFor at a time: copies of the callback used by concurrent solves
  // (a copied HjProblem) take turns, and one that finds it busy fills on its own thread.
  struct Shared {
    explicit Shared(int n) : pool(n) {}
    ThreadPool pool;
    std::mutex mu;
  };
  auto shared = std::make_shared<Shared>(threads);
  return [me, shared](double t, double* l) {
    std::unique_lock<std::mutex> lock(shared->mu, std::try_to_lock);
    me->FillPerSecond(t, l, lock.owns_lock() ? &shared->pool : nullptr);
  };
}

}  // namespace hh::growth
