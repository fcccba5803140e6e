// The nutrient climatology the growth model falls back on when a product has no nitrate or
// phosphate (issue 15 §1, "a climatology fallback").
//
// Contract: smooth zonal means of annual surface nitrate and phosphate (mmol m^-3), a hand fit to
// the shape of the World Ocean Atlas 2018 annual surface climatology: oligotrophic subtropical
// gyres (NO3 ~0.2, PO4 ~0.1), a modest equatorial upwelling bump, rising towards the subpolar
// North (NO3 ~9, PO4 ~0.8 by 60 N) and the Southern Ocean (NO3 ~22, PO4 ~1.6 by 60 S). Good to
// about a factor of two away from coasts and upwelling systems; it knows no longitude and no
// season, so answers that use it say so (GrowthProvenance). Pure functions.
#ifndef HITCHHIKE_SERVER_PLANNING_GROWTH_CLIMATOLOGY_H_
#define HITCHHIKE_SERVER_PLANNING_GROWTH_CLIMATOLOGY_H_

namespace hh::growth {

inline constexpr char kNutrientClimatologyName[] =
    "climatology (zonal-mean annual surface NO3/PO4, WOA18-shaped fit; no longitude or season)";

double ClimatologyNitrateMmolPm3(double lat_deg);
double ClimatologyPhosphateMmolPm3(double lat_deg);

}  // namespace hh::growth

#endif  // HITCHHIKE_SERVER_PLANNING_GROWTH_CLIMATOLOGY_H_
