#include "server/planning/hj/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_format.h"
#include "server/planning/common/thread_pool.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/hamiltonian.h"
#include "server/planning/hj/local_reach.h"

namespace hh {
namespace {

constexpr uint8_t kCleanX = 1, kCleanY = 2, kObstacle = 4, kFrozen = 8, kNearFrozen = 16;

class Solver {
 public:
  Solver(const HjProblem& p, const FlowField& f, const SolverOptions& o)
      : p_(p),
        f_(f),
        o_(o),
        g_(f.grid()),
        nx_(g_.nlon),
        ny_(g_.nlat),
        n_(g_.size()),
        pool_(std::max(1, std::min(o.threads, g_.nlat))) {}

  absl::StatusOr<ValueFunction> Run(SolveStats* stats);

 private:
  void Precompute();
  void PrecomputeBand();
  double AlphaMax(double t_hi, double t_lo) const;
  void Rhs(const std::vector<double>& phi, double t, std::vector<double>* rhs);
  template <SpatialScheme S>
  void RowRhs(int j, const double* phi, const float* u0, const float* u1, const float* v0,
              const float* v1, double w, double* rhs) const;
  // For a capped solve (skip_capped_): per row, the columns [live_lo_, live_hi_) hold every node
  // whose value is not the cap at the stage's time (set by Rhs), and [act_lo_, act_hi_) every
  // node whose stencil reaches one. Outside that range every value in the stencil equals the cap,
  // so dJ/ds is exactly 0 there and RowRhs skips the work.
  void ActiveColumns();
  // Returns which sides of the centre are blocked: bit 0 the low side, bit 1 the high side.
  int GatherSlow(const double* phi, int i, int j, bool along_x, double* v) const;
  // Sets the band nodes that the local model can decide to its value at time t.
  void ApplyBand(double t, std::vector<double>* phi) const;
  // The constraints on a state at time t: the band, then the TTR cap (HjProblem::ttr_cap_s).
  void Constrain(double t, std::vector<double>* phi);
  bool ObstacleBetween(double lon0, double lat0, double bearing_deg, double length_m) const;

  const HjProblem& p_;
  const FlowField& f_;
  const SolverOptions& o_;
  const LonLatGrid& g_;
  const int nx_, ny_;
  const size_t n_;
  ThreadPool pool_;
  int half_ = 3;
  double sigma_ = -1;  // -1 minimise, +1 maximise
  double inv_tau_ = 0;
  std::vector<double> inv_dx_m_;  // per row
  double inv_dy_m_ = 0;
  std::vector<uint8_t> flags_;
  std::vector<std::vector<int>> special_;  // per row: nodes the fast path must not decide
  std::vector<double> dx_, dy_, lcost_;
  std::vector<double> slice_alpha_;  // per flow slice
  // Free nodes next to the target (see PrecomputeBand) and the fixed geometry of their local
  // model: the target centre seen from the node (metres east, north) and the path's midpoint.
  struct BandNode {
    size_t c;
    double lon_deg, lat_deg;
    double to_east_m, to_north_m;
    double mid_lon_deg, mid_lat_deg;
  };
  std::vector<BandNode> band_;
  // The band's values at band_time_ (ApplyBand is called twice per step at t - dt).
  mutable std::vector<double> band_values_;
  mutable double band_time_ = std::numeric_limits<double>::quiet_NaN();
  // Per node, written by the WENO5 row loop: the node needs the fallback (schemes.h).
  mutable std::vector<double> rough_;
  bool skip_capped_ = false;
  std::vector<int> live_lo_, live_hi_, act_lo_, act_hi_;
  int64_t stages_ = 0;
};

void Solver::Precompute() {
  half_ = StencilHalfWidth(o_.scheme);
  sigma_ = p_.objective == Objective::kMinimize ? -1.0 : 1.0;
  inv_tau_ =
      std::isfinite(p_.discount_tau_s) && p_.discount_tau_s > 0 ? 1.0 / p_.discount_tau_s : 0.0;
  inv_dx_m_.resize(ny_);
  for (int j = 0; j < ny_; ++j) inv_dx_m_[j] = 1.0 / (g_.dlon_deg * g_.east_m_per_deg(j));
  inv_dy_m_ = 1.0 / (g_.dlat_deg * LonLatGrid::north_m_per_deg());
  flags_.assign(n_, 0);
  rough_.assign(n_, 0);
  auto blocked = [&](int i, int j) {
    if (i < 0 || i >= nx_ || j < 0 || j >= ny_) return true;
    const size_t c = g_.index(i, j);
    return p_.obstacle[c] || (!p_.frozen.empty() && p_.frozen[c]);
  };
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const size_t c = g_.index(i, j);
      uint8_t fl = 0;
      if (p_.obstacle[c]) fl |= kObstacle;
      if (!p_.frozen.empty() && p_.frozen[c]) fl |= kFrozen;
      bool cx = true, cy = true, near_frozen = false;
      for (int k = -half_; k <= half_; ++k) {
        cx = cx && !blocked(i + k, j);
        cy = cy && !blocked(i, j + k);
        for (const auto& [ii, jj] : {std::pair{i + k, j}, std::pair{i, j + k}}) {
          near_frozen = near_frozen || (ii >= 0 && ii < nx_ && jj >= 0 && jj < ny_ &&
                                        !p_.frozen.empty() && p_.frozen[g_.index(ii, jj)]);
        }
      }
      if (cx) fl |= kCleanX;
      if (cy) fl |= kCleanY;
      if (near_frozen) fl |= kNearFrozen;
      flags_[c] = fl;
    }
  }
  special_.assign(ny_, {});
  for (int j = 0; j < ny_; ++j) {
    const bool edge_row = j < half_ || j >= ny_ - half_;
    for (int i = 0; i < nx_; ++i) {
      const uint8_t fl = flags_[g_.index(i, j)];
      if (edge_row || i < half_ || i >= nx_ - half_ || (fl & (kObstacle | kFrozen)) ||
          (fl & (kCleanX | kCleanY)) != (kCleanX | kCleanY)) {
        special_[j].push_back(i);
      }
    }
  }
  PrecomputeBand();
  // Nodes whose whole stencil sits at the TTR cap have dJ/ds = 0 only when nothing else moves J:
  // no running cost and no discount (reachability).
  skip_capped_ =
      p_.ttr_cap_s > 0 && p_.running_cost.empty() && !p_.running_cost_at && inv_tau_ == 0;
  live_lo_.assign(ny_, 0);
  live_hi_.assign(ny_, nx_);
  act_lo_.assign(ny_, 0);
  act_hi_.assign(ny_, nx_);
  dx_.assign(n_, 0);
  dy_.assign(n_, 0);
  lcost_.assign(n_, 0);
  if (!p_.running_cost.empty()) lcost_ = p_.running_cost;
  slice_alpha_.assign(f_.num_times(), 0);
  for (int k = 0; k < f_.num_times(); ++k) {
    const float* u = f_.u_slice(k);
    const float* v = f_.v_slice(k);
    double amax = 0;
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        const size_t c = g_.index(i, j);
        if (flags_[c] & (kObstacle | kFrozen)) continue;
        const double a = (std::abs(u[c]) + p_.u_max_mps) * inv_dx_m_[j] +
                         (std::abs(v[c]) + p_.u_max_mps) * inv_dy_m_;
        amax = std::max(amax, a);
      }
    }
    slice_alpha_[k] = amax;
  }
}

// The target band: free nodes whose distance to the disk's edge is at most band_cells cells (at
// least the stencil half-width, so that no node outside the band reads a disk node). A node
// joins only when the straight path to the disk crosses no obstacle node, since the local model
// knows no land.
void Solver::PrecomputeBand() {
  band_.clear();
  if (!p_.local_target_band || p_.frozen.empty()) return;
  const TargetDisk& tg = p_.target;
  const double cells =
      std::max<double>(half_, o_.target_band_cells > 0 ? o_.target_band_cells : half_ + 1.0);
  const double dy_m = 1.0 / inv_dy_m_;
  for (int j = 0; j < ny_; ++j) {
    const double width_m = cells * std::max(1.0 / inv_dx_m_[j], dy_m);
    if (std::abs(g_.lat_deg(j) - tg.lat_deg) * LonLatGrid::north_m_per_deg() >
        tg.radius_m + width_m + dy_m) {
      continue;
    }
    for (int i = 0; i < nx_; ++i) {
      const size_t c = g_.index(i, j);
      if (flags_[c] & (kObstacle | kFrozen)) continue;
      const double lon = g_.lon_deg(i), lat = g_.lat_deg(j);
      const double d = GreatCircleDistanceM(lon, lat, tg.lon_deg, tg.lat_deg);
      if (d - tg.radius_m > width_m) continue;
      const double b = InitialBearingDeg(lon, lat, tg.lon_deg, tg.lat_deg);
      if (ObstacleBetween(lon, lat, b, d - tg.radius_m)) continue;
      BandNode node{c, lon, lat, d * std::sin(b * kDegToRad), d * std::cos(b * kDegToRad), 0, 0};
      DestinationPoint(lon, lat, b, 0.5 * (d - tg.radius_m), &node.mid_lon_deg, &node.mid_lat_deg);
      band_.push_back(node);
    }
  }
}

bool Solver::ObstacleBetween(double lon0, double lat0, double bearing_deg, double length_m) const {
  const double step_m = 0.25 * std::min(1.0 / inv_dy_m_, g_.dlon_deg * g_.east_m_per_deg(0));
  const int n = static_cast<int>(std::ceil(length_m / std::max(step_m, 1.0)));
  for (int k = 1; k <= n; ++k) {
    double lon, lat;
    DestinationPoint(lon0, lat0, bearing_deg, length_m * k / n, &lon, &lat);
    const int i = static_cast<int>(std::lround(g_.FracLon(lon)));
    const int j = static_cast<int>(std::lround(g_.FracLat(lat)));
    if (i < 0 || i >= nx_ || j < 0 || j >= ny_) return true;
    if (flags_[g_.index(i, j)] & kObstacle) return true;
  }
  return false;
}

// The local model (local_reach.h): a uniform current equal to the flow at the midpoint of the
// straight path to the disk, at the middle of the passage (two fixed-point passes), which makes
// it second order in the path length for a smooth flow. Where it says the disk is reached at
// t + T no later than t_end, J = t + T - t_end; where it is reached later, J is the gap left at
// t_end over the gap speed, as the terminal value defines it. Where the disk is out of reach in the
// local model (downstream of it in a current stronger than u_max) the node stays with the PDE,
// which can find detours the local model cannot see.
void Solver::ApplyBand(double t, std::vector<double>* phi) const {
  if (band_.empty()) return;
  if (t != band_time_) {
    const TargetDisk& tg = p_.target;
    const double um = p_.u_max_mps, t_end = p_.t_end_unix_s, tau = t_end - t;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    band_values_.resize(band_.size());
    for (size_t q = 0; q < band_.size(); ++q) {
      const BandNode& b = band_[q];
      const double de = b.to_east_m, dn = b.to_north_m;
      Velocity v;
      f_.Sample(b.lon_deg, b.lat_deg, t, &v);
      std::optional<double> T = UniformCurrentReachTime(de, dn, tg.radius_m, um, v.u_mps, v.v_mps);
      for (int pass = 0; pass < 2 && T.has_value(); ++pass) {
        if (!f_.Sample(b.mid_lon_deg, b.mid_lat_deg, std::min(t + 0.5 * *T, t_end), &v)) break;
        T = UniformCurrentReachTime(de, dn, tg.radius_m, um, v.u_mps, v.v_mps);
      }
      band_values_[q] = !T.has_value() ? nan
                        : *T <= tau
                            ? t - t_end + *T
                            : UniformCurrentGapM(de, dn, tg.radius_m, um, v.u_mps, v.v_mps, tau) /
                                  p_.gap_speed_mps;
    }
    band_time_ = t;
  }
  // NaN: the local model cannot decide the node; it stays with the PDE.
  for (size_t q = 0; q < band_.size(); ++q) {
    if (!std::isnan(band_values_[q])) (*phi)[band_[q].c] = band_values_[q];
  }
}

void Solver::Constrain(double t, std::vector<double>* phi) {
  ApplyBand(t, phi);
  if (!p_.value_ceiling.empty()) {
    double* x = phi->data();
    const double* ceiling = p_.value_ceiling.data();
    pool_.ParallelFor(ny_, [&](int jb, int je) {
      const size_t e = static_cast<size_t>(je) * nx_;
      for (size_t q = static_cast<size_t>(jb) * nx_; q < e; ++q) x[q] = std::min(x[q], ceiling[q]);
    });
  }
  if (!(p_.ttr_cap_s > 0)) return;
  const double cap = t - p_.t_end_unix_s + p_.ttr_cap_s;
  double* x = phi->data();
  pool_.ParallelFor(ny_, [&](int jb, int je) {
    const size_t e = static_cast<size_t>(je) * nx_;
    for (size_t q = static_cast<size_t>(jb) * nx_; q < e; ++q) {
      if (!(flags_[q] & (kObstacle | kFrozen))) x[q] = std::min(x[q], cap);
    }
  });
}

// Any stencil (the fast path's, or GatherSlow's at most 3 nodes each way) of a node outside
// [act_lo_, act_hi_) reads only nodes at the cap or obstacles: a superset is always exact.
void Solver::ActiveColumns() {
  constexpr int kReach = 3;
  for (int j = 0; j < ny_; ++j) {
    int lo = nx_, hi = 0;
    for (int q = std::max(0, j - kReach); q <= std::min(ny_ - 1, j + kReach); ++q) {
      if (live_lo_[q] < live_hi_[q]) {
        lo = std::min(lo, live_lo_[q]);
        hi = std::max(hi, live_hi_[q]);
      }
    }
    act_lo_[j] = lo < hi ? std::max(0, lo - kReach) : 0;
    act_hi_[j] = lo < hi ? std::min(nx_, hi + kReach) : 0;
  }
}

// Largest CFL rate over the flow slices that influence times in [t_lo, t_hi].
double Solver::AlphaMax(double t_hi, double t_lo) const {
  const TimeBracket hi = f_.Bracket(t_hi), lo = f_.Bracket(t_lo);
  double a = 0;
  for (int k = std::min(lo.k0, hi.k0); k <= std::max(lo.k1, hi.k1); ++k) {
    a = std::max(a, slice_alpha_[k]);
  }
  return a;
}

// Six differences around node (i, j) along one axis, for a node whose stencil touches an
// obstacle, the frozen set or the domain edge. Frozen nodes contribute their values (the caller
// then uses the first-order, monotone update: the frozen set's edge is a kink); obstacles and
// the edge block the stencil, and differences beyond a block repeat the nearest valid one on the
// same side (linear extrapolation of the free side), or 0.
int Solver::GatherSlow(const double* phi, int i, int j, bool along_x, double* v) const {
  const ptrdiff_t stride = along_x ? 1 : nx_;
  const int pos = along_x ? i : j, len = along_x ? nx_ : ny_;
  const size_t c = g_.index(i, j);
  double val[7];
  bool ok[7];
  for (int k = -3; k <= 3; ++k) {
    const int q = pos + k;
    ok[k + 3] = false;
    val[k + 3] = 0;
    if (q < 0 || q >= len) continue;
    const size_t cq = c + k * stride;
    const uint8_t f = flags_[cq];
    if (f & kObstacle) continue;
    val[k + 3] = phi[cq];
    ok[k + 3] = true;
  }
  // D_k = val[k+1] - val[k], k = -3..2, valid when both ends are.
  auto d = [&](int k) { return val[k + 4] - val[k + 3]; };
  const bool back_ok = ok[2], fwd_ok = ok[4];
  const double back = back_ok ? d(-1) : (fwd_ok ? d(0) : 0.0);
  const double fwd = fwd_ok ? d(0) : back;
  v[2] = back;
  v[3] = fwd;
  bool open = back_ok;
  for (int k = -2; k >= -3; --k) {
    open = open && ok[k + 3];
    v[k + 3] = open ? d(k) : v[k + 4];
  }
  open = fwd_ok;
  for (int k = 1; k <= 2; ++k) {
    open = open && ok[k + 4];
    v[k + 3] = open ? d(k) : v[k + 2];
  }
  return (back_ok ? 0 : 1) | (fwd_ok ? 0 : 2);
}

// At a blocked side the extrapolation must follow the characteristics. Where the optimal motion
// leaves the blocked side (information comes from the free side) the linear extrapolation above
// is kept: it is accurate. Where the motion points into the blocked side (an obstacle, the domain
// edge) linear extrapolation would take information from downwind and is unstable; the values
// beyond the block are set equal to the centre (zero differences), a wall across which J can
// neither rise nor fall, which keeps the scheme monotone.
inline void WallIfInflow(int blocked, double motion, double* v) {
  if ((blocked & 2) && motion > 0) v[3] = v[4] = v[5] = 0;
  if ((blocked & 1) && motion < 0) v[0] = v[1] = v[2] = 0;
}

template <SpatialScheme S>
void Solver::RowRhs(int j, const double* phi, const float* u0, const float* u1, const float* v0,
                    const float* v1, double w, double* rhs) const {
  constexpr int H = schemes::kHalfWidth<S>;
  const size_t row = static_cast<size_t>(j) * nx_;
  const double idx = inv_dx_m_[j], idy = inv_dy_m_, um = p_.u_max_mps, sg = sigma_;
  const double w0 = 1.0 - w, itau = inv_tau_;
  const ptrdiff_t nx = nx_;
  const double* __restrict dxr = dx_.data() + row;
  const double* __restrict dyr = dy_.data() + row;
  const double* __restrict lc = lcost_.data() + row;
  const double* __restrict ph = phi + row;
  double* __restrict out = rhs + row;
  double* __restrict rough = rough_.data() + row;
  const float* __restrict pu0 = u0 + row, * __restrict pu1 = u1 + row;
  const float* __restrict pv0 = v0 + row, * __restrict pv1 = v1 + row;
  // Fast path: every node whose stencils stay inside the grid, with no branches so that it
  // vectorises. Nodes whose stencils touch an obstacle, the frozen set or an edge are redone below.
  if (j >= H && j < ny_ - H) {
    const int iend = nx_ - H;
    int ib = H, ie = iend;
    if (skip_capped_) {
      ib = std::clamp(act_lo_[j], H, iend);
      ie = std::clamp(act_hi_[j], ib, iend);
      std::fill(out + H, out + ib, 0.0);
      std::fill(out + ie, out + iend, 0.0);
    }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
    for (int i = ib; i < ie; ++i) {
      double vx[6] = {0, 0, 0, 0, 0, 0}, vy[6] = {0, 0, 0, 0, 0, 0};
      for (int k = 3 - H; k < 3 + H; ++k) {
        vx[k] = dxr[i + k - 3];
        vy[k] = dyr[i + (k - 3) * nx];
      }
      const double ue = w0 * pu0[i] + w * pu1[i];
      const double vn = w0 * pv0[i] + w * pv1[i];
      out[i] = NodeRhs<S>(vx, vy, idx, idy, ue, vn, um, sg, lc[i], ph[i] * itau,
                          S == SpatialScheme::kWeno5 ? rough + i : nullptr);
    }
    // The WENO5 fallback, outside the vectorised loop (rare: narrow channels between jumps).
    if constexpr (S == SpatialScheme::kWeno5) {
      for (int i = ib; i < ie; ++i) {
        if (rough[i] == 0) continue;
        double vx[6], vy[6];
        for (int k = 0; k < 6; ++k) {
          vx[k] = dxr[i + k - 3];
          vy[k] = dyr[i + (k - 3) * nx];
        }
        out[i] = NodeRhs<S>(vx, vy, idx, idy, w0 * pu0[i] + w * pu1[i], w0 * pv0[i] + w * pv1[i],
                            um, sg, lc[i], ph[i] * itau);
      }
    }
  }
  for (const int i : special_[j]) {
    const size_t c = row + i;
    const uint8_t f = flags_[c];
    if (f & kObstacle) {
      out[i] = 0;
    } else if (f & kFrozen) {
      out[i] = p_.frozen_running_cost - ph[i] * itau;
    } else if (skip_capped_ && (i < act_lo_[j] || i >= act_hi_[j])) {
      out[i] = 0;
    } else {
      double vx[6] = {0, 0, 0, 0, 0, 0}, vy[6] = {0, 0, 0, 0, 0, 0};
      int bx = 0, by = 0;
      if (f & kCleanX) {
        for (int k = 3 - H; k < 3 + H; ++k) vx[k] = dxr[i + k - 3];
      } else {
        bx = GatherSlow(phi, i, j, true, vx);
      }
      if (f & kCleanY) {
        for (int k = 3 - H; k < 3 + H; ++k) vy[k] = dyr[i + (k - 3) * nx];
      } else {
        by = GatherSlow(phi, i, j, false, vy);
      }
      const double ue = w0 * pu0[i] + w * pu1[i];
      const double vn = w0 * pv0[i] + w * pv1[i];
      if (bx | by) {
        // Optimal motion f = v + sigma * u_max * p/|p| from the first-order differences.
        const double pe = 0.5 * (vx[2] + vx[3]) * idx, pn = 0.5 * (vy[2] + vy[3]) * idy;
        const double norm = std::sqrt(pe * pe + pn * pn);
        const double fe = ue + (norm > 0 ? sg * um * pe / norm : 0.0);
        const double fn = vn + (norm > 0 ? sg * um * pn / norm : 0.0);
        WallIfInflow(bx, fe, vx);
        WallIfInflow(by, fn, vy);
      }
      if (f & kNearFrozen) {
        // Next to the frozen set (for reachability: the free nodes of the band that the local
        // model cannot decide): the monotone first-order update on the actual frozen values.
        out[i] = NodeRhs<SpatialScheme::kFirstOrder>(vx, vy, idx, idy, ue, vn, um, sg, lc[i],
                                                     ph[i] * itau);
      } else {
        out[i] = NodeRhs<S>(vx, vy, idx, idy, ue, vn, um, sg, lc[i], ph[i] * itau);
      }
    }
  }
}

void Solver::Rhs(const std::vector<double>& phi, double t, std::vector<double>* rhs) {
  const double* ph = phi.data();
  pool_.ParallelFor(ny_, [&](int jb, int je) {
    for (int j = jb; j < je; ++j) {
      const size_t row = static_cast<size_t>(j) * nx_;
      for (int i = 0; i + 1 < nx_; ++i) dx_[row + i] = ph[row + i + 1] - ph[row + i];
      dx_[row + nx_ - 1] = 0;
      if (j + 1 < ny_) {
        for (int i = 0; i < nx_; ++i) dy_[row + i] = ph[row + nx_ + i] - ph[row + i];
      } else {
        for (int i = 0; i < nx_; ++i) dy_[row + i] = 0;
      }
      if (skip_capped_) {
        const double cap = t - p_.t_end_unix_s + p_.ttr_cap_s;
        auto at_cap = [&](int i) { return (flags_[row + i] & kObstacle) || ph[row + i] == cap; };
        int lo = 0, hi = nx_;
        while (lo < nx_ && at_cap(lo)) ++lo;
        while (hi > lo && at_cap(hi - 1)) --hi;
        live_lo_[j] = lo;
        live_hi_[j] = hi;
      }
    }
  });
  if (skip_capped_) ActiveColumns();
  if (p_.running_cost_at) p_.running_cost_at(t, lcost_.data());
  const TimeBracket b = f_.Bracket(t);
  const float *u0 = f_.u_slice(b.k0), *u1 = f_.u_slice(b.k1);
  const float *v0 = f_.v_slice(b.k0), *v1 = f_.v_slice(b.k1);
  double* out = rhs->data();
  pool_.ParallelFor(ny_, [&](int jb, int je) {
    for (int j = jb; j < je; ++j) {
      switch (o_.scheme) {
        case SpatialScheme::kFirstOrder:
          RowRhs<SpatialScheme::kFirstOrder>(j, ph, u0, u1, v0, v1, b.w, out);
          break;
        case SpatialScheme::kEno2:
          RowRhs<SpatialScheme::kEno2>(j, ph, u0, u1, v0, v1, b.w, out);
          break;
        case SpatialScheme::kWeno3:
          RowRhs<SpatialScheme::kWeno3>(j, ph, u0, u1, v0, v1, b.w, out);
          break;
        case SpatialScheme::kWeno5:
          RowRhs<SpatialScheme::kWeno5>(j, ph, u0, u1, v0, v1, b.w, out);
          break;
      }
    }
  });
  ++stages_;
}

absl::StatusOr<ValueFunction> Solver::Run(SolveStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (p_.terminal_value.size() != n_ || p_.obstacle.size() != n_ ||
      (!p_.frozen.empty() && p_.frozen.size() != n_) ||
      (!p_.running_cost.empty() && p_.running_cost.size() != n_) ||
      (!p_.value_ceiling.empty() && p_.value_ceiling.size() != n_)) {
    return absl::InvalidArgumentError("problem arrays do not match the flow grid");
  }
  if (!(o_.cfl > 0) || o_.cfl > 1.0) {
    return absl::InvalidArgumentError(absl::StrFormat("CFL must be in (0, 1], got %g", o_.cfl));
  }
  if (!(o_.output_interval_s > 0)) {
    return absl::InvalidArgumentError("output interval must be positive");
  }
  if (!(p_.t_end_unix_s > p_.t_start_unix_s)) {
    return absl::InvalidArgumentError("the horizon must be positive");
  }
  if (!(p_.u_max_mps >= 0)) return absl::InvalidArgumentError("u_max must be >= 0");
  Precompute();

  // Output times, ascending: t_start + k * interval, then t_end.
  std::vector<double> out_times;
  for (int k = 0;; ++k) {
    const double t = p_.t_start_unix_s + k * o_.output_interval_s;
    if (t >= p_.t_end_unix_s - 1e-6) break;
    out_times.push_back(t);
  }
  out_times.push_back(p_.t_end_unix_s);
  const int nout = static_cast<int>(out_times.size());
  const double slice_bytes = 4.0 * static_cast<double>(nout) * static_cast<double>(n_);
  if (slice_bytes > o_.max_output_bytes) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "%d output slices of %d nodes need %.1f GB, above the %.1f GB limit; use a longer output "
        "interval or a coarser grid",
        nout, n_, slice_bytes / 1e9, o_.max_output_bytes / 1e9));
  }
  std::vector<float> slices(static_cast<size_t>(nout) * n_);
  std::vector<double> phi = p_.terminal_value, tmp(n_), rhs(n_), stage(n_);
  // Stores (1 - w) * a + w * b as output slice k.
  auto store = [&](int k, const std::vector<double>& a, const std::vector<double>& b, double w) {
    float* s = slices.data() + static_cast<size_t>(k) * n_;
    for (size_t c = 0; c < n_; ++c) {
      s[c] = (flags_[c] & kObstacle)
                 ? std::numeric_limits<float>::infinity()
                 : static_cast<float>(w == 1.0 ? b[c] : (1 - w) * a[c] + w * b[c]);
    }
  };
  store(nout - 1, phi, phi, 1.0);

  auto axpy = [&](std::vector<double>& dst, double a, const std::vector<double>& x, double b,
                  const std::vector<double>& y, double c, const std::vector<double>& r) {
    // dst = a*x + b*(y + c*r)
    pool_.ParallelFor(ny_, [&](int jb, int je) {
      const size_t e = static_cast<size_t>(je) * nx_;
      for (size_t q = static_cast<size_t>(jb) * nx_; q < e; ++q) {
        dst[q] = a * x[q] + b * (y[q] + c * r[q]);
      }
    });
  };

  // phi holds J; rhs holds dJ/ds with s = t_end - t the backward time, so a step back in time
  // is phi <- phi + dt * rhs.
  double t = p_.t_end_unix_s;
  int steps = 0;
  int next_out = nout - 2;  // next output slice to fill, going back in time
  std::vector<double> prev(n_);
  while (next_out >= 0) {
    if (o_.cancel != nullptr && o_.cancel->load(std::memory_order_relaxed)) {
      return absl::CancelledError("solve cancelled");
    }
    if (o_.progress && (steps & 15) == 0) {
      o_.progress((p_.t_end_unix_s - t) / std::max(1e-9, p_.t_end_unix_s - p_.t_start_unix_s));
    }
    if (steps >= o_.max_steps) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "solve needs more than %d steps (currents up to %.1f m/s on this grid); refusing",
          o_.max_steps, f_.max_speed_mps()));
    }
    const double t_stop = p_.t_start_unix_s;
    double a = AlphaMax(t, t);
    double dt = a > 0 ? o_.cfl / a : (t - t_stop);
    a = AlphaMax(t, t - dt);
    if (a > 0) dt = std::min(dt, o_.cfl / a);
    if (o_.max_step_s > 0) dt = std::min(dt, o_.max_step_s);
    if (o_.exact_output_times) {
      const double t_next = out_times[next_out];
      if (t - dt < t_next + 1e-6 * dt) dt = t - t_next;
    } else if (t - dt < t_stop + 1e-6 * dt) {
      dt = t - t_stop;
    }
    prev.swap(phi);  // prev = J at t; phi is overwritten by the step below
    // Each stage's state belongs to a time (t - dt, t - dt/2, ...); the band is set at it.
    switch (o_.time_scheme) {
      case TimeScheme::kRk1:
        Rhs(prev, t, &rhs);
        axpy(phi, 0.0, prev, 1.0, prev, dt, rhs);
        break;
      case TimeScheme::kRk2:
        Rhs(prev, t, &rhs);
        axpy(stage, 0.0, prev, 1.0, prev, dt, rhs);
        Constrain(t - dt, &stage);
        Rhs(stage, t - dt, &rhs);
        axpy(phi, 0.5, prev, 0.5, stage, dt, rhs);
        break;
      case TimeScheme::kRk3:
        Rhs(prev, t, &rhs);
        axpy(stage, 0.0, prev, 1.0, prev, dt, rhs);
        Constrain(t - dt, &stage);
        Rhs(stage, t - dt, &rhs);
        axpy(tmp, 0.75, prev, 0.25, stage, dt, rhs);
        Constrain(t - 0.5 * dt, &tmp);
        Rhs(tmp, t - 0.5 * dt, &rhs);
        axpy(phi, 1.0 / 3.0, prev, 2.0 / 3.0, tmp, dt, rhs);
        break;
    }
    Constrain(t - dt, &phi);
    const double t_new = t - dt;
    ++steps;
    // Output slices inside (t_new, t] are interpolated linearly between the two steps; the
    // slice at t_new itself (always the case for t_start) is exact.
    while (next_out >= 0 && out_times[next_out] >= t_new - 1e-6) {
      const double w = std::clamp((t - out_times[next_out]) / dt, 0.0, 1.0);
      store(next_out, prev, phi, w);
      --next_out;
    }
    t = t_new;
  }
  if (stats != nullptr) {
    stats->steps = steps;
    stats->cell_stage_updates = stages_ * static_cast<int64_t>(n_);
    stats->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  ValueMeta meta;
  meta.kind = p_.kind;
  meta.objective = p_.objective;
  meta.target = p_.target;
  meta.u_max_mps = p_.u_max_mps;
  meta.gap_speed_mps = p_.gap_speed_mps > 0 ? p_.gap_speed_mps : p_.u_max_mps;
  meta.spatial_scheme = SchemeName(o_.scheme);
  meta.time_scheme = SchemeName(o_.time_scheme);
  meta.cfl = o_.cfl;
  meta.forecast_id = o_.forecast_id.empty() ? f_.source_id() : o_.forecast_id;
  meta.discount_tau_s = p_.discount_tau_s;
  meta.created_unix_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  return ValueFunction(g_, std::move(out_times), std::move(slices), p_.obstacle, std::move(meta));
}

}  // namespace

absl::StatusOr<ValueFunction> SolveBackward(const HjProblem& problem, const FlowField& flow,
                                            const SolverOptions& options, SolveStats* stats) {
  Solver s(problem, flow, options);
  return s.Run(stats);
}

}  // namespace hh
