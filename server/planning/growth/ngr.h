// The seaweed Net Growth Rate model of issue 15 §1 (the seed's NGR, after Wu et al.): light,
// temperature and nutrient limitation, growth and respiration, per day and per second.
//
// Contract (exactly the formulas; parameters in SpeciesParams):
//   light        I_m = I_s * exp(-k_w * Z_m),  f_I = (I_m / I_opt) * exp(1 - I_m / I_opt)
//   temperature  T_x = T_min if T <= T_opt else T_max,  X = (T - T_opt) / (T_x - T_opt),
//                f_T = exp(-2.3 * X^2)
//   nutrients    f_NP = min(NO3 / (2 + NO3), PO4 / (0.1 + PO4))   (mmol m^-3; negatives as 0)
//   rates        growth = mu_max * f_T * f_NP * f_I,  respiration = 0.015 * 1.047^(T - 20)
//                NGR = growth - respiration (day^-1); NGR / 86400 in s^-1; dm/dt = NGR * m.
// Species: presets "tropical" (T_opt 20, T_max 25, T_min 0 deg C) and "temperate" (12, 20, 5),
// or any custom set that passes ValidateSpecies. Pure functions; no state.
#ifndef HITCHHIKE_SERVER_PLANNING_GROWTH_NGR_H_
#define HITCHHIKE_SERVER_PLANNING_GROWTH_NGR_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace hh::growth {

inline constexpr double kSecondsPerDay = 86400.0;

struct SpeciesParams {
  std::string name = "custom";
  double t_opt_c = 20;
  double t_min_c = 0;
  double t_max_c = 25;
  double mu_max_per_day = 0.2;
  double k_w_per_m = 0.04;   // light attenuation in water
  double z_m_m = 5;          // cultivation depth Z_m
  double i_opt_wpm2 = 180;   // optimal irradiance
  double k_no3_mmolpm3 = 2;  // half-saturation constants of f_NP
  double k_po4_mmolpm3 = 0.1;
  double resp_20c_per_day = 0.015;  // respiration at 20 deg C
  double resp_theta = 1.047;        // respiration's temperature base
};

// "tropical" or "temperate" (case-insensitive); InvalidArgument naming the presets otherwise.
absl::StatusOr<SpeciesParams> SpeciesPreset(std::string_view name);

// Custom values: T_min < T_opt < T_max, every rate and constant positive and finite
// (InvalidArgument saying which is not).
absl::Status ValidateSpecies(const SpeciesParams& p);

double LightFactor(const SpeciesParams& p, double surface_irradiance_wpm2);
double TemperatureFactor(const SpeciesParams& p, double temperature_c);
double NutrientFactor(const SpeciesParams& p, double no3_mmolpm3, double po4_mmolpm3);
double RespirationPerDay(const SpeciesParams& p, double temperature_c);

struct NgrTerms {
  double f_i = 0, f_t = 0, f_np = 0;
  double growth_per_day = 0, respiration_per_day = 0, ngr_per_day = 0;
  double ngr_per_s() const { return ngr_per_day / kSecondsPerDay; }
};

NgrTerms Ngr(const SpeciesParams& p, double temperature_c, double no3_mmolpm3, double po4_mmolpm3,
             double surface_irradiance_wpm2);

}  // namespace hh::growth

#endif  // HITCHHIKE_SERVER_PLANNING_GROWTH_NGR_H_
