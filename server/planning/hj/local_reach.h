// The exact reachability answer of a disk target in a uniform, steady current on a tangent
// plane: the local model the solver uses next to the target (docs/numerics.md, "Target band").
//
// Contract: (to_east_m, to_north_m) is the target centre seen from the vessel, d = c - x, in
// metres east and north. The vessel moves at v + u with |u| <= u_max. It reaches the disk of radius
// r at the smallest T >= 0 with |d - v T| <= r + u_max T. All inputs in SI units.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_LOCAL_REACH_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_LOCAL_REACH_H_

#include <optional>

namespace hh {

// Earliest time (s) at which the disk is reached; 0 inside it; nullopt if never.
std::optional<double> UniformCurrentReachTime(double to_east_m, double to_north_m, double radius_m,
                                              double u_max_mps, double ve_mps, double vn_mps);

// Gap (m, >= 0) between the disk and the set reachable at time tau (the disk of radius
// u_max * tau around x + v * tau): the closest approach to the disk's edge at tau.
double UniformCurrentGapM(double to_east_m, double to_north_m, double radius_m, double u_max_mps,
                          double ve_mps, double vn_mps, double tau_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_LOCAL_REACH_H_
