#include "server/serving/zones.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hh::serving {
namespace {

using google::protobuf::ListValue;
using google::protobuf::Value;

absl::Status Bad(const std::string& what, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat(what, ": ", why));
}

// One polygon's rings: [[[lon, lat], ...], ...].
absl::StatusOr<Polygon> ReadPolygon(const std::string& what, const Value& rings, int* positions) {
  if (rings.kind_case() != Value::kListValue) {
    return Bad(what, "coordinates must be an array of rings");
  }
  Polygon p;
  const ListValue& rl = rings.list_value();
  if (rl.values_size() == 0) return Bad(what, "a polygon needs at least its outer ring");
  for (int k = 0; k < rl.values_size(); ++k) {
    const std::string ring_name = absl::StrCat(what, " ring ", k);
    const Value& ring = rl.values(k);
    if (ring.kind_case() != Value::kListValue) {
      return Bad(ring_name, "a ring must be an array of [lon, lat] positions");
    }
    std::vector<LonLatPoint>& out = p.rings.emplace_back();
    for (int m = 0; m < ring.list_value().values_size(); ++m) {
      const Value& pos = ring.list_value().values(m);
      if (pos.kind_case() != Value::kListValue || pos.list_value().values_size() < 2 ||
          pos.list_value().values(0).kind_case() != Value::kNumberValue ||
          pos.list_value().values(1).kind_case() != Value::kNumberValue) {
        return Bad(ring_name, absl::StrFormat("position %d must be [lon, lat] numbers", m));
      }
      if (++*positions > kMaxZonePositions) {
        return Bad(what, absl::StrFormat("a zone holds at most %d positions", kMaxZonePositions));
      }
      out.push_back(
          {pos.list_value().values(0).number_value(), pos.list_value().values(1).number_value()});
    }
  }
  if (absl::Status s = NormalizePolygon(what, &p); !s.ok()) return s;
  return p;
}

}  // namespace

absl::StatusOr<std::vector<Polygon>> ParseZoneGeometry(const std::string& what,
                                                       const google::protobuf::Struct& geometry) {
  const auto type = geometry.fields().find("type");
  const auto coords = geometry.fields().find("coordinates");
  if (type == geometry.fields().end() || type->second.kind_case() != Value::kStringValue) {
    return Bad(what, "geometry needs a \"type\": \"Polygon\" or \"MultiPolygon\"");
  }
  if (coords == geometry.fields().end()) return Bad(what, "geometry needs \"coordinates\"");
  std::vector<Polygon> out;
  int positions = 0;
  const std::string& t = type->second.string_value();
  if (t == "Polygon") {
    auto p = ReadPolygon(absl::StrCat(what, " polygon 0"), coords->second, &positions);
    if (!p.ok()) return p.status();
    out.push_back(*std::move(p));
  } else if (t == "MultiPolygon") {
    if (coords->second.kind_case() != Value::kListValue ||
        coords->second.list_value().values_size() == 0) {
      return Bad(what, "MultiPolygon coordinates must be a non-empty array of polygons");
    }
    const ListValue& pl = coords->second.list_value();
    if (pl.values_size() > kMaxZonePolygons) {
      return Bad(what, absl::StrFormat("a zone holds at most %d polygons", kMaxZonePolygons));
    }
    for (int k = 0; k < pl.values_size(); ++k) {
      auto p = ReadPolygon(absl::StrCat(what, " polygon ", k), pl.values(k), &positions);
      if (!p.ok()) return p.status();
      out.push_back(*std::move(p));
    }
  } else {
    return Bad(what, absl::StrCat("geometry type must be Polygon or MultiPolygon, got \"",
                                  t.substr(0, 40), "\""));
  }
  return out;
}

}  // namespace hh::serving
