// The parametric ocean behind synthetic_ocean.h (internal to server/sim/synth): a jet, eddies,
// oscillations and noise drawn from a seed, and forecast perturbations of them.
//
// Contract: DrawOceanModel and DrawForecastErrors are deterministic in their arguments.
// EvaluateSlice adds nothing on land and multiplies by the coastal factor; it writes u, v for
// every node of the grid (row-major, south to north). Distances are km in a local east/north
// plane centred on the region (x = R cos(lat_c) dlon, y = R dlat).
#ifndef HITCHHIKE_SERVER_SIM_SYNTH_OCEAN_MODEL_H_
#define HITCHHIKE_SERVER_SIM_SYNTH_OCEAN_MODEL_H_

#include <cstdint>
#include <vector>

#include "server/planning/geo/lonlat_grid.h"
#include "server/sim/synth/synthetic_ocean.h"

namespace hh::synth {

struct JetMode {
  double amp_km, wavenumber_per_km, omega_per_day, phase_rad;
};
struct Jet {
  double angle_rad, offset_km, speed_mps, width_km;
  double core_xi_km, core_len_km;  // full strength around along-jet coordinate core_xi
  std::vector<JetMode> modes;
};
struct Eddy {
  double x0_km, y0_km;  // centre at birth
  double drift_x_kmpd, drift_y_kmpd;
  double radius_km, peak_mps;   // signed: > 0 counter-clockwise
  double birth_day, life_days;  // days since the start
};
struct NoiseMode {
  double kx_per_km, ky_per_km, omega_per_day, phase_rad, amp_mps;
};
struct Oscillation {
  double inertial_mps, inertial_omega_per_day, inertial_phase_rad;
  double tide_mps, tide_phase_rad;
};

struct OceanModel {
  double lon_c_deg, lat_c_deg, km_per_deg_lon, km_per_deg_lat;
  double start_unix_s;
  Jet jet;
  std::vector<Eddy> eddies;
  std::vector<NoiseMode> noise;
  Oscillation osc;
};

// Per-forecast error directions (unit normals); their effect grows with lead time.
struct ForecastErrors {
  double issue_day;  // days since the start
  std::vector<double> eddy_dx, eddy_dy, eddy_amp, eddy_radius;
  std::vector<double> jet_phase, jet_amp;
  double jet_offset, jet_speed, osc_phase, osc_amp;
  std::vector<NoiseMode> noise;  // the forecast's own (wrong) small scales
  // SyntheticOceanOptions::error_scale and error_free_hours (in seconds); see synthetic_ocean.h.
  double error_scale = 1.0;
  double error_free_s = 0;
};

OceanModel DrawOceanModel(const SyntheticOceanOptions& options, const LonLatGrid& grid);
ForecastErrors DrawForecastErrors(const OceanModel& model, uint64_t seed, int issue_day);

// Coastal factor per node: 0 on land, smoothstep(distance / fade) in water (1 with no land).
std::vector<float> CoastFactor(const LonLatGrid& grid, const std::vector<uint8_t>& land,
                               double fade_km);

// Velocities at time t for the truth (errors == nullptr) or a forecast. A forecast with
// error_scale 0, or at a lead below error_free_s, takes the truth's path (bit-identical).
void EvaluateSlice(const OceanModel& model, const ForecastErrors* errors,
                   const SynthComponents& components, const LonLatGrid& grid,
                   const std::vector<float>& coast, double t_unix_s, float* u, float* v);

}  // namespace hh::synth

#endif  // HITCHHIKE_SERVER_SIM_SYNTH_OCEAN_MODEL_H_
