// Per-seed, per-region normalisation of the synthetic forecast errors, internal to
// server/sim/synth.
//
// The error model (ocean_model.h) perturbs features: eddy positions and amplitudes, the jet's
// path, oscillation phases, small scales. How many m/s of error that makes depends on how
// energetic the drawn ocean is, so one fixed scale gave a mean RMSE of 0.24 m/s on one seed and
// region and 0.40 m/s on another. ErrorNormalisation returns the factor f such that forecasts
// drawn with error scale f have a mean vector RMSE of kTargetMeanRmseMps.
//
// Contract:
// - "Mean RMSE" is what `hitchhike forecast-error` measures against the truth files: the mean
//   over leads 0, 6, ..., horizon hours of the per-lead vector RMSE sqrt(mean(du^2 + dv^2)),
//   pooled over the forecasts whose valid time lies inside the truth period. It is estimated on
//   up to 6 of the period's forecasts and on the water nodes of a sub-grid (every k-th node
//   each way, about 2048 nodes at most). The error-free window is ignored: it is a separate
//   knob, applied after normalisation.
// - Deterministic in its arguments. The result lies in [kMinFactor, kMaxFactor]; it is clamped
//   there when the ocean is too quiet (or the unscalable part of the error too large) to reach
//   the target.
#ifndef HITCHHIKE_SERVER_SIM_SYNTH_ERROR_NORMALISATION_H_
#define HITCHHIKE_SERVER_SIM_SYNTH_ERROR_NORMALISATION_H_

#include <vector>

#include "server/planning/geo/lonlat_grid.h"
#include "server/sim/synth/ocean_model.h"
#include "server/sim/synth/synthetic_ocean.h"

namespace hh::synth {

inline constexpr double kTargetMeanRmseMps = 0.2;  // HYCOM's published 0-5 day figure
inline constexpr double kMinFactor = 1.0 / 16, kMaxFactor = 16;

double ErrorNormalisation(const OceanModel& model, const SyntheticOceanOptions& options,
                          const LonLatGrid& grid, const std::vector<float>& coast);

}  // namespace hh::synth

#endif  // HITCHHIKE_SERVER_SIM_SYNTH_ERROR_NORMALISATION_H_
