// Api (api.h): CreateWhatIf (the what-if itself runs in whatif.h).
#include "absl/strings/str_cat.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::CheckPosition;

// ---- What-if ----

absl::Status Api::CreateWhatIf(const Caller& c, const v1::CreateWhatIfRequest& r,
                               v1::Operation* out) {
  if (absl::Status s = CheckOwner(c, "mission", r.mission(), "missions"); !s.ok()) return s;
  for (int i = 0; i < r.starts_size(); ++i) {
    const std::string field = absl::StrCat("starts[", i, "]");
    v1::LonLat p;
    p.set_lon_deg(r.starts(i).lon_deg());
    p.set_lat_deg(r.starts(i).lat_deg());
    if (absl::Status s = CheckPosition(field.c_str(), p); !s.ok()) return s;
  }
  auto op = backend_->CreateWhatIf(c.operator_id, r);
  if (!op.ok()) return op.status();
  *out = *std::move(op);
  return absl::OkStatus();
}

}  // namespace hh::serving
