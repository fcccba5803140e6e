// HYCOM / RTOFS / GOFS files: water_u / water_v (huge-float or 999 fill, GrADS attributes,
// lon/lat possibly without units, optional depth dimension).
#include "server/ingest/grid_reader.h"
#include "server/ingest/reader.h"

namespace hh {
namespace {

class HycomReaderImpl : public ForecastReader {
 public:
  std::string name() const override { return "hycom"; }
  bool Recognises(int ncid) const override {
    return ingest::HasVar(ncid, "water_u") && ingest::HasVar(ncid, "water_v");
  }
  absl::StatusOr<Forecast> Read(int ncid, const std::string& path,
                                const ReadOptions& options) const override {
    ingest::VelocityLookup u{.standard_names = {},
                             .standard_name_words = {},
                             .names = {"water_u"},
                             .direction = "eastward"};
    ingest::VelocityLookup v{.standard_names = {},
                             .standard_name_words = {},
                             .names = {"water_v"},
                             .direction = "northward"};
    absl::StatusOr<int> uid = ingest::FindVelocity(ncid, path, options.u_var, u);
    if (!uid.ok()) return uid.status();
    absl::StatusOr<int> vid = ingest::FindVelocity(ncid, path, options.v_var, v);
    if (!vid.ok()) return vid.status();
    return ingest::ReadGridded(ncid, path, *uid, *vid, name(), options);
  }
};

}  // namespace

const ForecastReader& HycomReader() {
  static const HycomReaderImpl* const kReader = new HycomReaderImpl();
  return *kReader;
}

}  // namespace hh
