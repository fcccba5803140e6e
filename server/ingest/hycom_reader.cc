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
    return ingest::ReadWithLookups(ncid, path, u, v, name(), options);
  }
};

}  // namespace

const ForecastReader& HycomReader() {
  static const HycomReaderImpl* const kReader = new HycomReaderImpl();
  return *kReader;
}

}  // namespace hh
