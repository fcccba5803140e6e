// The numerical Hamiltonian of the planning PDE at one node: the local Lax-Friedrichs flux for
// G(p) = p.v + sigma*u_max*|p| (sigma = -1 minimise, +1 maximise), with the dissipation bounded
// over the box of one-sided derivatives. Pure inline functions, shared by the solver's fast
// (vectorised) and boundary paths. See docs/numerics.md.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_HAMILTONIAN_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_HAMILTONIAN_H_

#include <algorithm>
#include <cmath>

#include "server/planning/hj/schemes.h"

namespace hh {

// Local Lax-Friedrichs coefficient for one axis: max |dH/dp_a| = max |v_a + su * p_a/|p|| over
// the box spanned by the one-sided derivatives (a in [am, ap], b in [bm, bp]). p_a/|p| grows with
// p_a and its magnitude grows as |p_b| shrinks, so its extremes lie at box corners or on p_b = 0.
// Never exceeds |v_a| + u_max.
inline double DissipationRate(double am, double ap, double bm, double bp, double va, double su) {
  const double alo = std::min(am, ap), ahi = std::max(am, ap);
  const double babs_lo =
      (std::min(bm, bp) <= 0 && std::max(bm, bp) >= 0) ? 0.0 : std::min(std::abs(bm), std::abs(bp));
  const double babs_hi = std::max(std::abs(bm), std::abs(bp));
  auto ratio = [](double a, double b) {
    const double h = std::sqrt(a * a + b * b);
    return h > 0 ? a / h : 0.0;
  };
  // Largest and smallest p_a/|p| on the box.
  const double smax = ratio(ahi, ahi > 0 ? babs_lo : babs_hi);
  const double smin = ratio(alo, alo < 0 ? babs_lo : babs_hi);
  const bool degenerate = alo == 0 && ahi == 0 && babs_hi == 0;
  const double r1 = std::abs(va + su * (degenerate ? -1.0 : smin));
  const double r2 = std::abs(va + su * (degenerate ? 1.0 : smax));
  return std::max(r1, r2);
}

// dJ/ds at one free node from its six x and six y differences (per cell), with OneSidedRobust
// (the WENO5 fallback). With `rough` given (WENO5 only), the plain reconstruction is used and
// *rough says whether the node needs the fallback: the solver's vectorised loop.
template <SpatialScheme S>
inline double NodeRhs(const double* vx, const double* vy, double idx, double idy, double ue,
                      double vn, double um, double sg, double lcost, double phi_tau,
                      double* rough = nullptr) {
  double xm, xp, ym, yp;
  if constexpr (S == SpatialScheme::kWeno5) {
    if (rough != nullptr) {
      const int rx = schemes::Weno5OneSidedFlagged(vx, &xm, &xp);
      const int ry = schemes::Weno5OneSidedFlagged(vy, &ym, &yp);
      *rough = (rx | ry) != 0 ? 1.0 : 0.0;  // bitwise: no branch in the vectorised loop
    } else {
      schemes::OneSidedRobust<S>(vx, &xm, &xp);
      schemes::OneSidedRobust<S>(vy, &ym, &yp);
    }
  } else {
    schemes::OneSided<S>(vx, &xm, &xp);
    schemes::OneSided<S>(vy, &ym, &yp);
  }
  xm *= idx;
  xp *= idx;
  ym *= idy;
  yp *= idy;
  const double pe = 0.5 * (xm + xp), pn = 0.5 * (ym + yp);
  const double ham = pe * ue + pn * vn + sg * um * std::sqrt(pe * pe + pn * pn);
  const double ax = DissipationRate(xm, xp, ym, yp, ue, sg * um);
  const double ay = DissipationRate(ym, yp, xm, xp, vn, sg * um);
  return ham + 0.5 * (ax * (xp - xm) + ay * (yp - ym)) + lcost - phi_tau;
}

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_HAMILTONIAN_H_
