#include "server/serving/names.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "server/serving/auth/key_store.h"
#include "server/serving/errors.h"

namespace hh::serving {

bool IsValidId(const std::string& id) {
  // One AIP-122 rule for every id: the key store's (operator ids are ids like any other).
  return auth::ValidateOperatorId(id).ok();
}

absl::StatusOr<std::string> ParseOperatorName(const std::string& field, const std::string& name) {
  std::vector<std::string> parts = absl::StrSplit(name, '/');
  if (parts.size() != 2 || parts[0] != "operators" || !IsValidId(parts[1])) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must look like operators/{operator}, got \"", EchoValue(name), "\""));
  }
  return parts[1];
}

absl::StatusOr<ChildName> ParseChildName(const std::string& field, const std::string& name,
                                         const std::string& collection) {
  std::vector<std::string> parts = absl::StrSplit(name, '/');
  if (parts.size() != 4 || parts[0] != "operators" || !IsValidId(parts[1]) ||
      parts[2] != collection || !IsValidId(parts[3])) {
    return absl::InvalidArgumentError(absl::StrCat(field, " must look like operators/{operator}/",
                                                   collection, "/{id}, got \"", EchoValue(name),
                                                   "\""));
  }
  return ChildName{parts[1], parts[3]};
}

std::string ChildResourceName(const std::string& operator_id, const std::string& collection,
                              const std::string& id) {
  return absl::StrCat("operators/", operator_id, "/", collection, "/", id);
}

double ToUnixSeconds(const google::protobuf::Timestamp& t) {
  return static_cast<double>(t.seconds()) + 1e-9 * t.nanos();
}

google::protobuf::Timestamp FromUnixSeconds(double unix_s) {
  google::protobuf::Timestamp t;
  double whole = std::floor(unix_s);
  int nanos = static_cast<int>(std::llround((unix_s - whole) * 1e9));
  if (nanos >= 1000000000) {
    whole += 1;
    nanos -= 1000000000;
  }
  t.set_seconds(static_cast<int64_t>(whole));
  t.set_nanos(nanos);
  return t;
}

bool IsSet(const google::protobuf::Timestamp& t) { return t.seconds() != 0 || t.nanos() != 0; }

}  // namespace hh::serving
