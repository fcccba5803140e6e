// Great-circle geometry on the sphere of radius kEarthRadiusM. Angles in degrees, lengths in m.
//
// Contract: pure functions, no state. Bearings are clockwise from true north in [0, 360).
#ifndef HITCHHIKE_SERVER_PLANNING_GEO_SPHERE_H_
#define HITCHHIKE_SERVER_PLANNING_GEO_SPHERE_H_

namespace hh {

// Haversine great-circle distance.
double GreatCircleDistanceM(double lon1_deg, double lat1_deg, double lon2_deg, double lat2_deg);
// Initial bearing of the great circle from point 1 to point 2.
double InitialBearingDeg(double lon1_deg, double lat1_deg, double lon2_deg, double lat2_deg);
// The point reached after travelling distance_m along a great circle at the given bearing.
void DestinationPoint(double lon_deg, double lat_deg, double bearing_deg, double distance_m,
                      double* out_lon_deg, double* out_lat_deg);
// Normalises an angle in degrees into [0, 360).
double NormalizeBearingDeg(double deg);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_GEO_SPHERE_H_
