#include "storage/risk_map_blob.h"

#include <array>
#include <cstdlib>
#include <span>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "storage/fs_util.h"

namespace hh::storage {
namespace {

std::string Num(double x) { return absl::StrFormat("%.17g", x); }
double ParseNum(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

// The per-(start, cell) fields after the probabilities, in blob order (M: RiskMap or const).
template <typename M>
auto CellFields(M& m) {
  return std::array{&m.time_to_strand_p10_s, &m.time_to_strand_p50_s, &m.time_to_strand_p90_s,
                    &m.forecast_time_to_strand_s, &m.left_domain_fraction};
}

}  // namespace

absl::Status WriteRiskMapBlob(const std::string& path, const RiskMap& map, const BlobMeta& extra) {
  if (absl::Status s = map.Validate(); !s.ok()) return s;
  const size_t per_h = map.starts_unix_s.size() * map.grid.size();
  // The probabilities are (start, horizon, cell); the blob wants one (start, cell) field per
  // horizon.
  std::vector<std::vector<float>> by_h(map.horizons_s.size(), std::vector<float>(per_h));
  for (size_t s = 0; s < map.starts_unix_s.size(); ++s) {
    for (size_t h = 0; h < map.horizons_s.size(); ++h) {
      for (size_t q = 0; q < map.grid.size(); ++q) {
        by_h[h][s * map.grid.size() + q] =
            map.probability[map.ProbabilityIndex(static_cast<int>(s), static_cast<int>(h), q)];
      }
    }
  }
  BlobSpec spec;
  spec.kind = BlobKind::kRiskMap;
  spec.grid = map.grid;
  spec.times_unix_s = map.starts_unix_s;
  for (const std::vector<float>& f : by_h) spec.fields.push_back(f);
  for (const std::vector<float>* f : CellFields(map)) spec.fields.push_back(*f);
  spec.mask = map.obstacle;
  std::vector<std::string> hs;
  for (double h : map.horizons_s) hs.push_back(Num(h));
  spec.meta = {{"horizons_s", absl::StrJoin(hs, ",")},
               {"members", absl::StrFormat("%d", map.members)},
               {"error_rmse_mps", Num(map.error_rmse_mps)},
               {"error_model", map.error_model},
               {"forecast_id", map.forecast_id},
               {"forecast_end_unix_s", Num(map.forecast_end_unix_s)},
               {"dt_s", Num(map.dt_s)}};
  spec.meta.insert(spec.meta.end(), extra.begin(), extra.end());
  return WriteBlobFile(path, spec);
}

absl::StatusOr<std::string> PublishRiskMapBlob(const std::string& dir, const std::string& file,
                                               const RiskMap& map, const BlobMeta& extra) {
  return PublishFileDurably(
      dir, file, [&](const std::string& tmp) { return WriteRiskMapBlob(tmp, map, extra); });
}

absl::StatusOr<RiskMap> LoadRiskMapBlob(const std::string& path) {
  auto blob = MappedBlob::Open(path);
  if (!blob.ok()) return blob.status();
  const MappedBlob& b = **blob;
  RiskMap m;
  for (absl::string_view h : absl::StrSplit(b.MetaValue("horizons_s"), ',', absl::SkipEmpty())) {
    m.horizons_s.push_back(ParseNum(std::string(h)));
  }
  const int nh = static_cast<int>(m.horizons_s.size());
  if (b.kind() != BlobKind::kRiskMap || nh == 0 || b.num_fields() != nh + 5) {
    return absl::FailedPreconditionError(
        absl::StrFormat("blob %s does not hold a risk map", b.path()));
  }
  m.grid = b.grid();
  m.starts_unix_s.assign(b.times_unix_s().begin(), b.times_unix_s().end());
  const size_t n = m.grid.size(), ns = m.starts_unix_s.size();
  m.probability.resize(ns * nh * n);
  for (int h = 0; h < nh; ++h) {
    const std::span<const float> f = b.field(h);
    for (size_t s = 0; s < ns; ++s) {
      for (size_t q = 0; q < n; ++q) {
        m.probability[m.ProbabilityIndex(static_cast<int>(s), h, q)] = f[s * n + q];
      }
    }
  }
  int k = nh;
  for (std::vector<float>* f : CellFields(m)) {
    const std::span<const float> src = b.field(k++);
    f->assign(src.begin(), src.end());
  }
  m.obstacle.assign(b.mask().begin(), b.mask().end());
  m.members = std::atoi(b.MetaValue("members").c_str());
  m.error_rmse_mps = ParseNum(b.MetaValue("error_rmse_mps"));
  m.error_model = b.MetaValue("error_model");
  m.forecast_id = b.MetaValue("forecast_id");
  m.forecast_end_unix_s = ParseNum(b.MetaValue("forecast_end_unix_s"));
  m.dt_s = ParseNum(b.MetaValue("dt_s"));
  if (absl::Status s = m.Validate(); !s.ok()) {
    return absl::DataLossError(absl::StrFormat("%s: %s", path, s.message()));
  }
  return m;
}

}  // namespace hh::storage
