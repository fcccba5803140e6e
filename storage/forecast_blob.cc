#include "storage/forecast_blob.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "absl/strings/str_format.h"

namespace hh::storage {

absl::Status WriteForecastBlob(const std::string& path, const Forecast& forecast,
                               const WriteFault& fault) {
  const FlowField& flow = forecast.flow;
  if (flow.num_times() == 0) return absl::InvalidArgumentError("forecast has no time steps");
  const size_t count = flow.grid().size() * static_cast<size_t>(flow.num_times());
  BlobSpec spec;
  spec.kind = BlobKind::kForecast;
  spec.grid = flow.grid();
  spec.times_unix_s = flow.times_unix_s();
  spec.fields = {std::span<const float>(flow.u_slice(0), count),
                 std::span<const float>(flow.v_slice(0), count)};
  spec.mask = flow.land_mask();
  spec.meta = {{"source", forecast.source},
               {"product", forecast.product},
               {"issue_unix_s", absl::StrFormat("%.17g", forecast.issue_unix_s)},
               {"flow_source_id", flow.source_id()}};
  for (const std::string& f : forecast.files) spec.meta.emplace_back("file", f);
  for (const auto& [k, val] : forecast.ingest_meta) spec.meta.emplace_back(k, val);
  return WriteBlobFile(path, spec, fault);
}

absl::StatusOr<Forecast> ForecastFromBlob(const MappedBlob& blob) {
  if (blob.kind() != BlobKind::kForecast || blob.num_fields() != 2) {
    return absl::FailedPreconditionError(
        absl::StrFormat("blob %s does not hold a forecast", blob.path()));
  }
  const auto u = blob.field(0);
  const auto v = blob.field(1);
  const auto mask = blob.mask();
  const size_t n = blob.grid().size();
  std::vector<float> uu(u.begin(), u.end());
  std::vector<float> vv(v.begin(), v.end());
  // FlowField derives land from non-finite values; mark land nodes so the mask survives.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t c = 0; c < n; ++c) {
    if (!mask[c]) continue;
    uu[c] = nan;  // one non-finite value makes the node land at every time
  }
  const auto times = blob.times_unix_s();
  absl::StatusOr<FlowField> flow =
      FlowField::Create(blob.grid(), std::vector<double>(times.begin(), times.end()), std::move(uu),
                        std::move(vv), blob.MetaValue("flow_source_id"));
  if (!flow.ok()) return flow.status();
  Forecast fc;
  fc.source = blob.MetaValue("source");
  fc.product = blob.MetaValue("product");
  fc.issue_unix_s = std::strtod(blob.MetaValue("issue_unix_s").c_str(), nullptr);
  for (const auto& [k, val] : blob.meta()) {
    if (k == "file") fc.files.push_back(val);
    if (k.starts_with("ingest.")) fc.ingest_meta.emplace_back(k, val);
  }
  fc.flow = *std::move(flow);
  return fc;
}

}  // namespace hh::storage
