// Analytic current fields for tests and demos, evaluated anywhere and sampled onto a grid.
//
// Contract: every AnalyticFlow is a pure function (lon_deg, lat_deg, t_unix_s) -> Velocity in
// m/s. Local Cartesian offsets are measured on the sphere from a reference point: east
// x = R*cos(lat)*dlon, north y = R*dlat (radians).
#ifndef HITCHHIKE_SERVER_PLANNING_FLOW_ANALYTIC_H_
#define HITCHHIKE_SERVER_PLANNING_FLOW_ANALYTIC_H_

#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

struct AnalyticFlow {
  std::string kind;
  std::function<Velocity(double lon_deg, double lat_deg, double t_unix_s)> at;
};

AnalyticFlow ZeroFlow();
AnalyticFlow UniformFlow(double u_mps, double v_mps);
// Uniform in space, varying in time: u(t) = u0 + du*sin(2*pi*(t - t0)/period), same for v.
AnalyticFlow UniformOscillatingFlow(double u0_mps, double v0_mps, double du_mps, double dv_mps,
                                    double period_s, double t0_unix_s);
// Rigid rotation about (lon_c, lat_c): velocity = omega x r in the local tangent plane
// (positive omega is counter-clockwise).
AnalyticFlow RigidRotationFlow(double lon_c_deg, double lat_c_deg, double omega_rad_per_s);
// Linear shear u = k*y, v = 0, with y the northward distance in metres from lat_ref.
AnalyticFlow LinearShearFlow(double k_per_s, double lat_ref_deg);
// Shadden's double gyre on the box [lon0, lon1] x [lat0, lat1] (mapped to [0,2] x [0,1]):
// psi = A sin(pi f) sin(pi y), f = eps sin(w t) x^2 + (1 - 2 eps sin(w t)) x, with the peak speed
// pi*A given in m/s. eps = 0 is steady.
AnalyticFlow DoubleGyreFlow(double lon0_deg, double lon1_deg, double lat0_deg, double lat1_deg,
                            double peak_speed_mps, double epsilon, double period_s,
                            double t0_unix_s);
// A "current highway": constant (u, v) inside lat0 <= lat <= lat1, zero outside.
AnalyticFlow HighwayFlow(double lat0_deg, double lat1_deg, double u_mps, double v_mps);

// A zonal jet u = peak * exp(-(y / width)^2), v = 0, with y the northward distance in metres
// from lat_axis: a steady current much stronger than u_max along a narrow axis.
AnalyticFlow GaussianJetFlow(double lat_axis_deg, double peak_mps, double width_m);

// Samples an analytic flow at every node and time.
absl::StatusOr<FlowField> SampleFlow(const AnalyticFlow& flow, const LonLatGrid& grid,
                                     std::vector<double> times_unix_s);
// Evenly spaced times t0, t0 + step, ..., up to and including t0 + span (span >= 0).
std::vector<double> EvenTimes(double t0_unix_s, double span_s, double step_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_FLOW_ANALYTIC_H_
