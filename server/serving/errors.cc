#include "server/serving/errors.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/cord.h"
#include "absl/strings/string_view.h"

namespace hh {

std::string EchoValue(std::string_view value, size_t max_bytes) {
  if (value.size() <= max_bytes) return std::string(value);
  size_t cut = max_bytes;
  // Back up over UTF-8 continuation bytes (10xxxxxx) so no sequence is split.
  while (cut > 0 && (static_cast<unsigned char>(value[cut]) & 0xC0) == 0x80) --cut;
  return std::string(value.substr(0, cut)) + "... (" + std::to_string(value.size()) + " bytes)";
}

absl::Status BoundForClients(absl::Status s) {
  if (s.ok()) return s;
  std::optional<google::rpc::ErrorInfo> info = GetErrorInfo(s);
  const bool long_message = s.message().size() > kMaxErrorMessageBytes;
  bool long_metadata = false;
  if (info) {
    for (const auto& kv : info->metadata()) long_metadata |= kv.second.size() > kMaxEchoBytes;
  }
  if (!long_message && !long_metadata) return s;
  absl::Status out(
      s.code(), long_message ? EchoValue(std::string_view(s.message().data(), s.message().size()),
                                         kMaxErrorMessageBytes)
                             : std::string(s.message()));
  s.ForEachPayload(
      [&](absl::string_view url, const absl::Cord& value) { out.SetPayload(url, value); });
  if (long_metadata) {
    for (auto& kv : *info->mutable_metadata()) {
      if (kv.second.size() > kMaxEchoBytes) kv.second = EchoValue(kv.second);
    }
    out.SetPayload(kErrorInfoTypeUrl, absl::Cord(info->SerializeAsString()));
  }
  return out;
}

absl::Status WithErrorInfo(absl::Status s, std::string reason,
                           std::map<std::string, std::string> metadata) {
  if (s.ok()) return s;
  google::rpc::ErrorInfo info;
  info.set_reason(std::move(reason));
  info.set_domain(kErrorDomain);
  for (auto& [k, v] : metadata) (*info.mutable_metadata())[k] = std::move(v);
  s.SetPayload(kErrorInfoTypeUrl, absl::Cord(info.SerializeAsString()));
  return s;
}

absl::Status WithRetryAfter(absl::Status s, double seconds) {
  if (s.ok()) return s;
  if (!(seconds > 0)) seconds = 0;              // Also catches NaN.
  seconds = std::min(seconds, 315576000000.0);  // Duration's documented maximum.
  google::rpc::RetryInfo info;
  double whole = std::floor(seconds);
  int64_t secs = static_cast<int64_t>(whole);
  int32_t nanos = static_cast<int32_t>(std::lround((seconds - whole) * 1e9));
  if (nanos >= 1000000000) {
    ++secs;
    nanos -= 1000000000;
  }
  info.mutable_retry_delay()->set_seconds(secs);
  info.mutable_retry_delay()->set_nanos(nanos);
  s.SetPayload(kRetryInfoTypeUrl, absl::Cord(info.SerializeAsString()));
  return s;
}

std::optional<google::rpc::ErrorInfo> GetErrorInfo(const absl::Status& s) {
  absl::optional<absl::Cord> payload = s.GetPayload(kErrorInfoTypeUrl);
  if (!payload.has_value()) return std::nullopt;
  google::rpc::ErrorInfo info;
  if (!info.ParseFromString(std::string(*payload))) return std::nullopt;
  return info;
}

std::optional<double> GetRetryAfterSeconds(const absl::Status& s) {
  absl::optional<absl::Cord> payload = s.GetPayload(kRetryInfoTypeUrl);
  if (!payload.has_value()) return std::nullopt;
  google::rpc::RetryInfo info;
  if (!info.ParseFromString(std::string(*payload))) return std::nullopt;
  return static_cast<double>(info.retry_delay().seconds()) + info.retry_delay().nanos() * 1e-9;
}

int HttpStatusFromCode(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kOk:
      return 200;
    case absl::StatusCode::kCancelled:
      return 499;
    case absl::StatusCode::kUnknown:
      return 500;
    case absl::StatusCode::kInvalidArgument:
      return 400;
    case absl::StatusCode::kDeadlineExceeded:
      return 504;
    case absl::StatusCode::kNotFound:
      return 404;
    case absl::StatusCode::kAlreadyExists:
      return 409;
    case absl::StatusCode::kPermissionDenied:
      return 403;
    case absl::StatusCode::kResourceExhausted:
      return 429;
    case absl::StatusCode::kFailedPrecondition:
      return 400;
    case absl::StatusCode::kAborted:
      return 409;
    case absl::StatusCode::kOutOfRange:
      return 400;
    case absl::StatusCode::kUnimplemented:
      return 501;
    case absl::StatusCode::kInternal:
      return 500;
    case absl::StatusCode::kUnavailable:
      return 503;
    case absl::StatusCode::kDataLoss:
      return 500;
    case absl::StatusCode::kUnauthenticated:
      return 401;
    default:
      return 500;
  }
}

std::string CodeName(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kOk:
      return "OK";
    case absl::StatusCode::kCancelled:
      return "CANCELLED";
    case absl::StatusCode::kUnknown:
      return "UNKNOWN";
    case absl::StatusCode::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case absl::StatusCode::kDeadlineExceeded:
      return "DEADLINE_EXCEEDED";
    case absl::StatusCode::kNotFound:
      return "NOT_FOUND";
    case absl::StatusCode::kAlreadyExists:
      return "ALREADY_EXISTS";
    case absl::StatusCode::kPermissionDenied:
      return "PERMISSION_DENIED";
    case absl::StatusCode::kResourceExhausted:
      return "RESOURCE_EXHAUSTED";
    case absl::StatusCode::kFailedPrecondition:
      return "FAILED_PRECONDITION";
    case absl::StatusCode::kAborted:
      return "ABORTED";
    case absl::StatusCode::kOutOfRange:
      return "OUT_OF_RANGE";
    case absl::StatusCode::kUnimplemented:
      return "UNIMPLEMENTED";
    case absl::StatusCode::kInternal:
      return "INTERNAL";
    case absl::StatusCode::kUnavailable:
      return "UNAVAILABLE";
    case absl::StatusCode::kDataLoss:
      return "DATA_LOSS";
    case absl::StatusCode::kUnauthenticated:
      return "UNAUTHENTICATED";
    default:
      return "UNKNOWN";
  }
}

google::rpc::Status ToRpcStatus(const absl::Status& s) {
  google::rpc::Status out;
  out.set_code(static_cast<int>(s.code()));
  out.set_message(std::string(s.message()));
  std::vector<std::pair<std::string, std::string>> payloads;
  s.ForEachPayload([&](absl::string_view url, const absl::Cord& value) {
    payloads.emplace_back(std::string(url), std::string(value));
  });
  std::sort(payloads.begin(), payloads.end(), [](const auto& a, const auto& b) {
    bool a_info = a.first == kErrorInfoTypeUrl, b_info = b.first == kErrorInfoTypeUrl;
    if (a_info != b_info) return a_info;
    return a.first < b.first;
  });
  for (auto& [url, value] : payloads) {
    google::protobuf::Any* any = out.add_details();
    any->set_type_url(std::move(url));
    any->set_value(std::move(value));
  }
  return out;
}

}  // namespace hh
