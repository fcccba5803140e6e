#include "server/transport/rest/error_response.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/types/optional.h"
#include "google/protobuf/any.pb.h"
#include "google/rpc/error_details.pb.h"
#include "hitchhike/v1/common.pb.h"
#include "server/planning/common/proto_json.h"
#include "server/serving/errors.h"
#include "server/transport/rest/router.h"

namespace hh::rest {
namespace {

// Error bodies must not echo huge input back (a 1 MB mission_id in a 400): messages are cut at
// 1 KiB, ErrorInfo reason/domain/metadata strings at 256 bytes.
constexpr size_t kMaxErrorMessageBytes = 1024;
constexpr size_t kMaxErrorFieldBytes = 256;

// Length of the valid UTF-8 sequence starting at s[i], or 0 when it is not valid (overlong
// forms, surrogates and code points above U+10FFFF are invalid).
size_t Utf8SequenceLength(absl::string_view s, size_t i) {
  const auto c = static_cast<unsigned char>(s[i]);
  if (c < 0x80) return 1;
  size_t len;
  uint32_t cp;
  if ((c & 0xE0) == 0xC0) {
    len = 2;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    len = 3;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    len = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (size_t k = 1; k < len; ++k) {
    const auto cc = static_cast<unsigned char>(s[i + k]);
    if ((cc & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (cc & 0x3F);
  }
  if (len == 2 && cp < 0x80) return 0;
  if (len == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) return 0;
  if (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) return 0;
  return len;
}

// Valid UTF-8 (invalid bytes become U+FFFD), at most about max_bytes long.
std::string SanitizeUtf8(absl::string_view s, size_t max_bytes = kMaxErrorMessageBytes) {
  std::string out;
  out.reserve(std::min(s.size(), max_bytes) + 8);
  for (size_t i = 0; i < s.size();) {
    if (out.size() >= max_bytes) {
      out += "...";
      break;
    }
    size_t len = Utf8SequenceLength(s, i);
    if (len == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out.append(s.data() + i, len);
      i += len;
    }
  }
  return out;
}

}  // namespace

bool IsValidUtf8(absl::string_view s) {
  for (size_t i = 0; i < s.size();) {
    size_t len = Utf8SequenceLength(s, i);
    if (len == 0) return false;
    i += len;
  }
  return true;
}

absl::Status BadRequest(absl::string_view reason, absl::string_view message) {
  return WithErrorInfo(absl::InvalidArgumentError(SanitizeUtf8(message)), std::string(reason));
}

RestResponse ErrorResponse(const absl::Status& status, int http_status) {
  absl::Status s = status.ok() ? absl::InternalError("error response for an OK status") : status;
  RestResponse resp;
  resp.status = http_status > 0 ? http_status : HttpStatusFromCode(s.code());
  hitchhike::v1::ErrorBody body;
  hitchhike::v1::ErrorBody::Error* e = body.mutable_error();
  e->set_code(resp.status);
  e->set_message(SanitizeUtf8(s.message()));
  e->set_status(CodeName(s.code()));
  google::rpc::ErrorInfo info;
  if (std::optional<google::rpc::ErrorInfo> given = GetErrorInfo(s)) {
    info.set_reason(SanitizeUtf8(given->reason(), kMaxErrorFieldBytes));
    info.set_domain(SanitizeUtf8(given->domain(), kMaxErrorFieldBytes));
    for (const auto& [k, v] : given->metadata()) {
      (*info.mutable_metadata())[SanitizeUtf8(k, kMaxErrorFieldBytes)] =
          SanitizeUtf8(v, kMaxErrorFieldBytes);
    }
  } else {
    info.set_reason(CodeName(s.code()));
    info.set_domain(kErrorDomain);
  }
  e->add_details()->PackFrom(info);
  if (absl::optional<absl::Cord> payload = s.GetPayload(kRetryInfoTypeUrl)) {
    google::rpc::RetryInfo retry;
    if (retry.ParseFromString(std::string(*payload))) {
      e->add_details()->PackFrom(retry);
      if (s.code() == absl::StatusCode::kResourceExhausted ||
          s.code() == absl::StatusCode::kUnavailable) {
        double seconds = std::max(0.0, static_cast<double>(retry.retry_delay().seconds()) +
                                           retry.retry_delay().nanos() * 1e-9);
        seconds = std::min(std::ceil(seconds), 1e9);
        resp.headers.emplace_back("Retry-After", absl::StrCat(static_cast<int64_t>(seconds)));
      }
    }
  }
  if (!MessageToJson(body, &resp.body).ok()) {
    resp.body.clear();
    e->clear_details();
    if (!MessageToJson(body, &resp.body).ok()) resp.body.clear();
  }
  return resp;
}

}  // namespace hh::rest
