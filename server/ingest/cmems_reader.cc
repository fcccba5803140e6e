// Copernicus Marine files: uo / vo (or utotal / vtotal), NaN or packed-short fill, int64 time,
// scalar or dimensioned depth.
#include "server/ingest/grid_reader.h"
#include "server/ingest/reader.h"

namespace hh {
namespace {

class CmemsReaderImpl : public ForecastReader {
 public:
  std::string name() const override { return "cmems"; }
  bool Recognises(int ncid) const override {
    return (ingest::HasVar(ncid, "uo") && ingest::HasVar(ncid, "vo")) ||
           (ingest::HasVar(ncid, "utotal") && ingest::HasVar(ncid, "vtotal"));
  }
  absl::StatusOr<Forecast> Read(int ncid, const std::string& path,
                                const ReadOptions& options) const override {
    ingest::VelocityLookup u{.standard_names = {},
                             .standard_name_words = {},
                             .names = {"uo", "utotal"},
                             .direction = "eastward"};
    ingest::VelocityLookup v{.standard_names = {},
                             .standard_name_words = {},
                             .names = {"vo", "vtotal"},
                             .direction = "northward"};
    // One pair: uo/vo when both are there, else utotal/vtotal when both are, else the pair of
    // which one half is there (so that a refusal names the missing half, not the other pair).
    const bool uo = ingest::HasVar(ncid, "uo"), vo = ingest::HasVar(ncid, "vo");
    const bool ut = ingest::HasVar(ncid, "utotal"), vt = ingest::HasVar(ncid, "vtotal");
    if (!(uo && vo) && ((ut && vt) || (!uo && !vo))) {
      u.names = {"utotal"};
      v.names = {"vtotal"};
    } else if (!(uo && vo)) {
      u.names = {"uo"};
      v.names = {"vo"};
    }
    return ingest::ReadWithLookups(ncid, path, u, v, name(), options);
  }
};

}  // namespace

const ForecastReader& CmemsReader() {
  static const CmemsReaderImpl* const kReader = new CmemsReaderImpl();
  return *kReader;
}

}  // namespace hh
