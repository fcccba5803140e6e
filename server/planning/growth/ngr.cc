#include "server/planning/growth/ngr.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_format.h"

namespace hh::growth {

absl::StatusOr<SpeciesParams> SpeciesPreset(std::string_view name) {
  const std::string n = absl::AsciiStrToLower(std::string(name));
  SpeciesParams p;
  if (n == "tropical") {
    p.name = "tropical";
    p.t_opt_c = 20;
    p.t_max_c = 25;
    p.t_min_c = 0;
    return p;
  }
  if (n == "temperate") {
    p.name = "temperate";
    p.t_opt_c = 12;
    p.t_max_c = 20;
    p.t_min_c = 5;
    return p;
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "unknown species '%s' (expected tropical or temperate, or custom parameters)", name));
}

absl::Status ValidateSpecies(const SpeciesParams& p) {
  if (!(std::isfinite(p.t_min_c) && std::isfinite(p.t_opt_c) && std::isfinite(p.t_max_c) &&
        p.t_min_c < p.t_opt_c && p.t_opt_c < p.t_max_c)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("species '%s': need T_min < T_opt < T_max, got %g, %g, %g deg C", p.name,
                        p.t_min_c, p.t_opt_c, p.t_max_c));
  }
  const struct {
    const char* what;
    double v;
  } positive[] = {{"mu_max", p.mu_max_per_day},
                  {"k_w", p.k_w_per_m},
                  {"Z_m", p.z_m_m},
                  {"I_opt", p.i_opt_wpm2},
                  {"K_NO3", p.k_no3_mmolpm3},
                  {"K_PO4", p.k_po4_mmolpm3},
                  {"respiration", p.resp_20c_per_day},
                  {"respiration base", p.resp_theta}};
  for (const auto& [what, v] : positive) {
    if (!(v > 0 && std::isfinite(v))) {
      return absl::InvalidArgumentError(
          absl::StrFormat("species '%s': %s must be positive and finite, got %g", p.name, what, v));
    }
  }
  return absl::OkStatus();
}

double LightFactor(const SpeciesParams& p, double surface_irradiance_wpm2) {
  const double im = std::max(surface_irradiance_wpm2, 0.0) * std::exp(-p.k_w_per_m * p.z_m_m);
  const double r = im / p.i_opt_wpm2;
  return r * std::exp(1.0 - r);
}

double TemperatureFactor(const SpeciesParams& p, double temperature_c) {
  const double tx = temperature_c <= p.t_opt_c ? p.t_min_c : p.t_max_c;
  const double x = (temperature_c - p.t_opt_c) / (tx - p.t_opt_c);
  return std::exp(-2.3 * x * x);
}

double NutrientFactor(const SpeciesParams& p, double no3, double po4) {
  no3 = std::max(no3, 0.0);
  po4 = std::max(po4, 0.0);
  return std::min(no3 / (p.k_no3_mmolpm3 + no3), po4 / (p.k_po4_mmolpm3 + po4));
}

double RespirationPerDay(const SpeciesParams& p, double temperature_c) {
  return p.resp_20c_per_day * std::pow(p.resp_theta, temperature_c - 20.0);
}

NgrTerms Ngr(const SpeciesParams& p, double temperature_c, double no3, double po4,
             double surface_irradiance_wpm2) {
  NgrTerms t;
  t.f_i = LightFactor(p, surface_irradiance_wpm2);
  t.f_t = TemperatureFactor(p, temperature_c);
  t.f_np = NutrientFactor(p, no3, po4);
  t.growth_per_day = p.mu_max_per_day * t.f_t * t.f_np * t.f_i;
  t.respiration_per_day = RespirationPerDay(p, temperature_c);
  t.ngr_per_day = t.growth_per_day - t.respiration_per_day;
  return t;
}

}  // namespace hh::growth
