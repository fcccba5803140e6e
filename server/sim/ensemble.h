// Forecast-error ensembles for the what-if service: a smooth random perturbation
// of a current field, standing in for the error between a forecast and the true ocean.
//
// Contract:
// - PerturbFlow(base, rmse, seed, member): member 0 returns base unchanged (a copy). Member
//   k >= 1 adds the sum of kPerturbationModes random-phase streamfunction Fourier modes drawn
//   from synth::Rng(MixSeed(seed, k)): wavelengths uniform in [50, 300] km, directions uniform,
//   periods uniform in [2, 10] days (each mode drifts in phase over time). Velocities come from
//   the streamfunction with the spherical metric (u = -1/R dpsi/dphi, v = 1/(R cos phi)
//   dpsi/dlambda), so the perturbation is divergence-free on the sphere.
// - The perturbation is scaled so that its RMSE over water, sqrt(mean over water nodes and all
//   times of (du^2 + dv^2)), equals rmse_mps; it is zero on land and obstacles (the land mask is
//   the base's, unchanged).
// - Deterministic in (seed, member) for a given grid and times; no threads.
#ifndef HITCHHIKE_SERVER_SIM_ENSEMBLE_H_
#define HITCHHIKE_SERVER_SIM_ENSEMBLE_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"

namespace hh::sim {

inline constexpr int kPerturbationModes = 8;
inline constexpr double kPerturbationMinWavelengthM = 50e3;
inline constexpr double kPerturbationMaxWavelengthM = 300e3;

// One streamfunction Fourier mode: wavenumber (kx, ky) in rad/m with |k| = kn, amplitude,
// phase, and angular frequency in rad/s.
struct PerturbationMode {
  double kx = 0, ky = 0, kn = 0, amp = 0, phase = 0, omega = 0;
};

// The kPerturbationModes modes of member k (the draws PerturbFlow uses).
std::vector<PerturbationMode> DrawPerturbationModes(uint64_t seed, int member);

// Member k's perturbation at a point, without building a field (the stranding ensembles evaluate
// it along tracks): the same modes and velocities as PerturbFlow about the origin (lon0, lat0,
// t0), scaled so that its expected mean square is rmse_mps^2 (sum(amp^2) / 2 over the modes)
// instead of PerturbFlow's mean over a grid's water nodes. Member 0 or rmse 0: zero everywhere.
class PointPerturbation {
 public:
  PointPerturbation(double rmse_mps, uint64_t seed, int member, double lon0_deg, double lat0_deg,
                    double t0_unix_s);
  Velocity At(double lon_deg, double lat_deg, double t_unix_s) const;

 private:
  std::vector<PerturbationMode> modes_;
  double scale_ = 0;
  double lon0_deg_ = 0, phi0_ = 0, t0_unix_s_ = 0;
};

absl::StatusOr<FlowField> PerturbFlow(const FlowField& base, double rmse_mps, uint64_t seed,
                                      int member);

// sqrt(mean over the water nodes of `a` and all times of |a - b|^2); a and b must have the same
// grid and times (else -1).
double FlowRmseMps(const FlowField& a, const FlowField& b);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_ENSEMBLE_H_
