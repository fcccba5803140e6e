#include "server/serving/isochrones.h"

#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_format.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/serving/contours.h"

namespace hh::serving {

using google::protobuf::ListValue;
using google::protobuf::Struct;

absl::StatusOr<std::string> IsochronesGeoJson(const ValueFunction& vf, double t, double interval_s,
                                              const std::function<bool()>& expired) {
  if (absl::Status s = vf.CheckQuery(vf.grid().lon0_deg, vf.grid().lat0_deg, t); !s.ok()) {
    return s;
  }
  const LonLatGrid& g = vf.grid();
  const auto& times = vf.times_unix_s();
  int k = 0;
  while (k + 2 < vf.num_slices() && times[k + 1] <= t) ++k;
  const int k1 = std::min(k + 1, vf.num_slices() - 1);
  const double w = k1 == k ? 0 : std::clamp((t - times[k]) / (times[k1] - times[k]), 0.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> ttr(g.size(), nan);
  double max_ttr = 0;
  for (size_t q = 0; q < g.size(); ++q) {
    if (vf.obstacle()[q]) continue;
    const double j = (1 - w) * vf.slice(k)[q] + w * vf.slice(k1)[q];
    if (!(j <= 0)) continue;
    ttr[q] = std::max(0.0, vf.t_end() + j - t);
    max_ttr = std::max(max_ttr, ttr[q]);
  }
  Struct fc;
  (*fc.mutable_fields())["type"].set_string_value("FeatureCollection");
  ListValue* features = (*fc.mutable_fields())["features"].mutable_list_value();
  for (double level = interval_s; level < max_ttr; level += interval_s) {
    if (expired && expired()) {
      return absl::DeadlineExceededError("isochrone export ran past the request deadline");
    }
    Struct feature;
    (*feature.mutable_fields())["type"].set_string_value("Feature");
    Struct* props = (*feature.mutable_fields())["properties"].mutable_struct_value();
    (*props->mutable_fields())["ttr_s"].set_number_value(level);
    (*props->mutable_fields())["ttr_hours"].set_number_value(level / 3600);
    Struct* geom = (*feature.mutable_fields())["geometry"].mutable_struct_value();
    (*geom->mutable_fields())["type"].set_string_value("MultiLineString");
    ListValue* lines = (*geom->mutable_fields())["coordinates"].mutable_list_value();
    AddContourSegments(g, ttr, level, lines);
    *features->add_values()->mutable_struct_value() = std::move(feature);
  }
  std::string out;
  auto st = google::protobuf::util::MessageToJsonString(fc, &out);
  if (!st.ok()) return absl::InternalError(std::string(st.message()));
  return out;
}

}  // namespace hh::serving
