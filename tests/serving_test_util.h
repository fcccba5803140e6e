// The serving tests' common rig: a real Backend on DIR/data whose clock reads kT0 + 1 h (unless
// the options set one), holding one catalogued forecast (the given field, written as CF NetCDF
// to DIR/f.nc and ingested), and an Api on it with default limits.
#ifndef HITCHHIKE_TESTS_SERVING_TEST_UTIL_H_
#define HITCHHIKE_TESTS_SERVING_TEST_UTIL_H_

#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/flow_field.h"
#include "server/serving/api.h"
#include "tests/test_util.h"

namespace hh::serving::test_rig {

struct Rig {
  std::unique_ptr<Backend> backend;
  std::unique_ptr<Api> api;
};

inline absl::Status Open(const std::string& dir, const FlowField& forecast, BackendOptions o,
                         Rig* rig) {
  o.data_dir = dir + "/data";
  if (!o.now) o.now = [] { return test::kT0 + 3600; };
  auto b = Backend::Open(o);
  if (!b.ok()) return b.status();
  rig->backend = *std::move(b);
  rig->api = std::make_unique<Api>(rig->backend.get(), ApiLimits{});
  if (absl::Status s = WriteCfCurrents(forecast, dir + "/f.nc"); !s.ok()) return s;
  return rig->backend->IngestFiles({dir + "/f.nc"}, "", "", "").status();
}

}  // namespace hh::serving::test_rig

#endif  // HITCHHIKE_TESTS_SERVING_TEST_UTIL_H_
