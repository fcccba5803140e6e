#include "server/planning/hj/growth_solve.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "server/planning/hj/heading.h"

namespace hh {

absl::StatusOr<HjProblem> MakeGrowthProblem(const FlowField& flow,
                                            const growth::GrowthField& growth,
                                            const GrowthProblemSpec& spec, int cost_threads) {
  const LonLatGrid& g = flow.grid();
  if (!growth.grid().SameNodes(g)) {
    return absl::InvalidArgumentError("growth field and currents are on different grids");
  }
  if (!(spec.u_max_mps >= 0) || !std::isfinite(spec.u_max_mps)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("u_max must be finite and >= 0, got %g", spec.u_max_mps));
  }
  if (!(spec.t_end_unix_s > spec.t_start_unix_s)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("growth horizon must be positive (start %.0f, end %.0f)",
                        spec.t_start_unix_s, spec.t_end_unix_s));
  }
  if (!(spec.discount_tau_s > 0)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "discount tau must be positive (or infinite), got %g", spec.discount_tau_s));
  }
  if (!flow.CoversTime(spec.t_start_unix_s) || !flow.CoversTime(spec.t_end_unix_s)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("currents '%s' do not cover the growth horizon [%.0f, %.0f]",
                        flow.source_id(), spec.t_start_unix_s, spec.t_end_unix_s));
  }
  if (spec.t_start_unix_s < growth.t_start_unix_s() - 1e-6 ||
      spec.t_end_unix_s > growth.t_end_unix_s() + 1e-6) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the growth field spans [%.0f, %.0f], not the growth horizon [%.0f, %.0f]",
        growth.t_start_unix_s(), growth.t_end_unix_s(), spec.t_start_unix_s, spec.t_end_unix_s));
  }
  if (!spec.terminal_value.empty() && spec.terminal_value.size() != g.size()) {
    return absl::InvalidArgumentError("terminal value does not match the grid");
  }
  HjProblem p;
  p.kind = "running-cost";
  p.objective = Objective::kMaximize;
  p.u_max_mps = spec.u_max_mps;
  p.t_start_unix_s = spec.t_start_unix_s;
  p.t_end_unix_s = spec.t_end_unix_s;
  p.obstacle = flow.land_mask();
  p.terminal_value =
      spec.terminal_value.empty() ? std::vector<double>(g.size(), 0.0) : spec.terminal_value;
  for (size_t c = 0; c < g.size(); ++c) {
    if (p.obstacle[c]) {
      p.terminal_value[c] = 0;
    } else if (!std::isfinite(p.terminal_value[c])) {
      return absl::InvalidArgumentError("terminal value is not finite at a water node");
    }
  }
  p.discount_tau_s = spec.discount_tau_s;
  p.running_cost_at = growth.RunningCost(cost_threads);
  return p;
}

absl::StatusOr<std::shared_ptr<const growth::GrowthField>> GrowthFieldFor(
    const FlowField& flow, const growth::GrowthInputs& inputs, growth::GrowthFieldOptions options) {
  options.land = flow.land_mask();
  return growth::GrowthField::Build(flow.grid(), inputs, options);
}

absl::StatusOr<ValueFunction> SolveGrowth(const FlowField& flow, const growth::GrowthField& growth,
                                          const GrowthProblemSpec& spec,
                                          const SolverOptions& options, SolveStats* stats) {
  absl::StatusOr<HjProblem> p = MakeGrowthProblem(flow, growth, spec, options.threads);
  if (!p.ok()) return p.status();
  if (options.max_step_s > 0 || growth.max_step_s() <= 0) {
    return SolveBackward(*p, flow, options, stats);
  }
  SolverOptions o = options;
  o.max_step_s = growth.max_step_s();
  return SolveBackward(*p, flow, o, stats);
}

absl::StatusOr<LonLatGrid> GrowthGrid(const LonLatBox& box, double spacing_deg) {
  if (!(spacing_deg > 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("grid spacing must be positive, got %g", spacing_deg));
  }
  if (!(box.lon_max_deg > box.lon_min_deg) || !(box.lat_max_deg > box.lat_min_deg)) {
    return absl::InvalidArgumentError("growth box is empty");
  }
  const int nlon =
      static_cast<int>(std::floor((box.lon_max_deg - box.lon_min_deg) / spacing_deg + 1e-6)) + 1;
  const int nlat =
      static_cast<int>(std::floor((box.lat_max_deg - box.lat_min_deg) / spacing_deg + 1e-6)) + 1;
  return LonLatGrid::Create(box.lon_min_deg, box.lat_min_deg, spacing_deg, spacing_deg, nlon, nlat);
}

absl::StatusOr<LonLatBox> FineWindow(double lon, double lat, double side_deg,
                                     const LonLatBox& region) {
  if (!(side_deg > 0)) return absl::InvalidArgumentError("window side must be positive");
  if (!region.Contains(lon, lat)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "farm cluster (%.4f, %.4f) is outside the growth region [%g, %g] x [%g, %g]", lon, lat,
        region.lon_min_deg, region.lon_max_deg, region.lat_min_deg, region.lat_max_deg));
  }
  LonLatBox b{std::max(region.lon_min_deg, lon - 0.5 * side_deg),
              std::min(region.lon_max_deg, lon + 0.5 * side_deg),
              std::max(region.lat_min_deg, lat - 0.5 * side_deg),
              std::min(region.lat_max_deg, lat + 0.5 * side_deg)};
  return b;
}

absl::StatusOr<std::vector<double>> InterpolateValueOnto(const ValueFunction& vf, double t,
                                                         const LonLatGrid& dst,
                                                         const std::vector<uint8_t>& dst_obstacle) {
  if (dst_obstacle.size() != dst.size()) {
    return absl::InvalidArgumentError("obstacle mask does not match the grid");
  }
  const LonLatGrid& src = vf.grid();
  std::vector<double> out(dst.size(), 0.0);
  for (int j = 0; j < dst.nlat; ++j) {
    for (int i = 0; i < dst.nlon; ++i) {
      const size_t c = dst.index(i, j);
      if (dst_obstacle[c]) continue;
      const double lon = dst.lon_deg(i), lat = dst.lat_deg(j);
      if (absl::Status s = vf.CheckQuery(lon, lat, t); !s.ok()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "the coarse value does not cover the fine node (%.4f, %.4f) at %.0f: %s", lon, lat, t,
            s.message()));
      }
      double v = vf.ValueAt(lon, lat, t);
      if (!std::isfinite(v)) {
        // Every coarse corner is land (coastline resolution): the nearest coarse water node.
        const int ci = static_cast<int>(std::lround(src.FracLon(lon)));
        const int cj = static_cast<int>(std::lround(src.FracLat(lat)));
        double best_d = INFINITY;
        for (int dj = -2; dj <= 2; ++dj) {
          for (int di = -2; di <= 2; ++di) {
            const int ii = ci + di, jj = cj + dj;
            if (ii < 0 || jj < 0 || ii >= src.nlon || jj >= src.nlat) continue;
            if (vf.IsObstacleNode(ii, jj)) continue;
            const double d = std::hypot(src.lon_deg(ii) - lon, src.lat_deg(jj) - lat);
            if (d < best_d) {
              best_d = d;
              v = vf.ValueAt(src.lon_deg(ii), src.lat_deg(jj), t);
            }
          }
        }
        if (!std::isfinite(v)) {
          return absl::FailedPreconditionError(absl::StrFormat(
              "fine water node (%.4f, %.4f) has no coarse water node within two coarse cells", lon,
              lat));
        }
      }
      out[c] = v;
    }
  }
  return out;
}

absl::Status ValidateTwoLevelSpec(const TwoLevelGrowthSpec& s) {
  if (!(s.t_harvest_unix_s > s.t_now_unix_s)) {
    return absl::InvalidArgumentError(absl::StrFormat("harvest time %.0f is not after now (%.0f)",
                                                      s.t_harvest_unix_s, s.t_now_unix_s));
  }
  if (!(s.t_forecast_end_unix_s > s.t_now_unix_s)) {
    return absl::InvalidArgumentError(absl::StrFormat("forecast end %.0f is not after now (%.0f)",
                                                      s.t_forecast_end_unix_s, s.t_now_unix_s));
  }
  if (!(s.discount_tau_s > 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("discount tau must be positive (or infinite), got %g", s.discount_tau_s));
  }
  if (!(s.u_max_mps >= 0)) {
    return absl::InvalidArgumentError(absl::StrFormat("u_max must be >= 0, got %g", s.u_max_mps));
  }
  return absl::OkStatus();
}

absl::StatusOr<ValueFunction> SolveCoarseGrowth(const FlowField& averages,
                                                const growth::GrowthField& growth,
                                                const TwoLevelGrowthSpec& spec,
                                                const SolverOptions& options, SolveStats* stats) {
  if (absl::Status s = ValidateTwoLevelSpec(spec); !s.ok()) return s;
  if (!(spec.t_harvest_unix_s > spec.t_forecast_end_unix_s)) {
    return absl::FailedPreconditionError(
        "the harvest is within the forecast: the fine solve alone reaches it, no coarse level");
  }
  GrowthProblemSpec p;
  p.u_max_mps = spec.u_max_mps;
  p.t_start_unix_s = spec.t_forecast_end_unix_s;
  p.t_end_unix_s = spec.t_harvest_unix_s;
  p.discount_tau_s = spec.discount_tau_s;
  return SolveGrowth(averages, growth, p, options, stats);
}

absl::StatusOr<ValueFunction> SolveFineGrowth(const FlowField& forecast,
                                              const growth::GrowthField& growth,
                                              const ValueFunction* coarse,
                                              const TwoLevelGrowthSpec& spec,
                                              const SolverOptions& options, SolveStats* stats) {
  if (absl::Status s = ValidateTwoLevelSpec(spec); !s.ok()) return s;
  GrowthProblemSpec p;
  p.u_max_mps = spec.u_max_mps;
  p.t_start_unix_s = spec.t_now_unix_s;
  p.t_end_unix_s = std::min(spec.t_forecast_end_unix_s, spec.t_harvest_unix_s);
  p.discount_tau_s = spec.discount_tau_s;
  if (spec.t_harvest_unix_s > spec.t_forecast_end_unix_s) {
    if (coarse == nullptr) {
      return absl::InvalidArgumentError(
          "the harvest is after the forecast end: the fine solve needs the coarse value");
    }
    if (coarse->t_start() > spec.t_forecast_end_unix_s + 1e-6 ||
        coarse->t_end() < spec.t_forecast_end_unix_s - 1e-6) {
      return absl::InvalidArgumentError(
          absl::StrFormat("the coarse value spans [%.0f, %.0f], not the forecast end %.0f",
                          coarse->t_start(), coarse->t_end(), spec.t_forecast_end_unix_s));
    }
    const double t_fc = std::clamp(spec.t_forecast_end_unix_s, coarse->t_start(), coarse->t_end());
    absl::StatusOr<std::vector<double>> term =
        InterpolateValueOnto(*coarse, t_fc, forecast.grid(), forecast.land_mask());
    if (!term.ok()) return term.status();
    p.terminal_value = std::move(*term);
  }
  return SolveGrowth(forecast, growth, p, options, stats);
}

absl::StatusOr<GrowthAnswer> QueryGrowth(const ValueFunction& fine, const ValueFunction* coarse,
                                         double lon, double lat, double t) {
  const ValueFunction* vf = nullptr;
  std::string level, held;
  double tq = t;
  if (fine.CheckQuery(lon, lat, t).ok()) {
    vf = &fine;
    level = "fine";
  } else if (coarse != nullptr && coarse->CheckQuery(lon, lat, t).ok()) {
    vf = coarse;
    level = "coarse";
  } else if (coarse != nullptr && t >= fine.t_start() - 1e-6 && t < coarse->t_start() &&
             coarse->CheckQuery(lon, lat, coarse->t_start()).ok()) {
    // Outside the fine window during the forecast: the coarse value at its start (T_FC).
    vf = coarse;
    level = "coarse";
    tq = coarse->t_start();
    held = absl::StrFormat(
        "outside the fine window: heading and value from the coarse value at the forecast end "
        "(%.0f s ahead), which leaves out the growth before it",
        tq - t);
  } else {
    return absl::OutOfRangeError(absl::StrFormat(
        "(%.4f, %.4f) at %.0f is outside the growth values (fine [%.0f, %.0f]%s)", lon, lat, t,
        fine.t_start(), fine.t_end(),
        coarse ? absl::StrFormat(", coarse [%.0f, %.0f]", coarse->t_start(), coarse->t_end())
               : ""));
  }
  absl::StatusOr<PointAnswer> a = QueryPoint(*vf, lon, lat, tq);
  if (!a.ok()) return a.status();
  GrowthAnswer g;
  g.value = a->value;
  g.mass_ratio = std::isfinite(a->value) ? std::exp(a->value) : 0.0;
  g.heading_deg = a->heading_deg;
  g.thrust_fraction = a->thrust_fraction;
  g.level = level;
  g.note = held.empty() ? a->note : a->note.empty() ? held : held + "; " + a->note;
  return g;
}

}  // namespace hh
