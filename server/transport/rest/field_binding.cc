#include "server/transport/rest/field_binding.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/duration.pb.h"
#include "google/protobuf/timestamp.pb.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/time_util.h"
#include "server/transport/rest/error_response.h"
#include "server/transport/rest/json_strict.h"

namespace hh::rest {
namespace {

namespace pb = google::protobuf;

bool IsWellKnownLeaf(const pb::Descriptor* d) {
  static const std::set<std::string>* const kNames = new std::set<std::string>{
      "google.protobuf.Timestamp",   "google.protobuf.Duration",    "google.protobuf.FieldMask",
      "google.protobuf.DoubleValue", "google.protobuf.FloatValue",  "google.protobuf.Int64Value",
      "google.protobuf.UInt64Value", "google.protobuf.Int32Value",  "google.protobuf.UInt32Value",
      "google.protobuf.BoolValue",   "google.protobuf.StringValue", "google.protobuf.BytesValue"};
  return kNames->count(d->full_name()) > 0;
}

template <typename T>
bool ParseInt(absl::string_view v, T* out) {
  return absl::SimpleAtoi(v, out);
}

bool ParseDouble(absl::string_view v, double* out) {
  if (v == "Infinity") v = "inf";
  if (v == "-Infinity") v = "-inf";
  return absl::SimpleAtod(v, out);
}

// Sets (or, for repeated fields, appends) a scalar or enum field from its text form.
absl::Status SetScalar(pb::Message* m, const pb::FieldDescriptor* f, absl::string_view v,
                       absl::string_view reason) {
  const pb::Reflection* r = m->GetReflection();
  const bool rep = f->is_repeated();
  auto bad = [&](absl::string_view what) {
    return BadRequest(reason, absl::StrCat("invalid value for field \"", f->name(), "\" (", what,
                                           "): \"", v, "\""));
  };
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_INT32: {
      int32_t x;
      if (!ParseInt(v, &x)) return bad("int32");
      rep ? r->AddInt32(m, f, x) : r->SetInt32(m, f, x);
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_INT64: {
      int64_t x;
      if (!ParseInt(v, &x)) return bad("int64");
      rep ? r->AddInt64(m, f, x) : r->SetInt64(m, f, x);
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_UINT32: {
      uint32_t x;
      if (v.empty() || v[0] == '-' || !ParseInt(v, &x)) return bad("uint32");
      rep ? r->AddUInt32(m, f, x) : r->SetUInt32(m, f, x);
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_UINT64: {
      uint64_t x;
      if (v.empty() || v[0] == '-' || !ParseInt(v, &x)) return bad("uint64");
      rep ? r->AddUInt64(m, f, x) : r->SetUInt64(m, f, x);
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_DOUBLE: {
      double x;
      if (!ParseDouble(v, &x)) return bad("double");
      rep ? r->AddDouble(m, f, x) : r->SetDouble(m, f, x);
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_FLOAT: {
      double x;
      if (!ParseDouble(v, &x)) return bad("float");
      if (std::isfinite(x) && std::fabs(x) > 3.4028234663852886e38) return bad("float");
      rep ? r->AddFloat(m, f, static_cast<float>(x)) : r->SetFloat(m, f, static_cast<float>(x));
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_BOOL: {
      bool x;
      if (v == "true") {
        x = true;
      } else if (v == "false") {
        x = false;
      } else {
        return bad("bool: true or false");
      }
      rep ? r->AddBool(m, f, x) : r->SetBool(m, f, x);
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      const pb::EnumValueDescriptor* e = f->enum_type()->FindValueByName(std::string(v));
      int number;
      if (e == nullptr && ParseInt(v, &number)) e = f->enum_type()->FindValueByNumber(number);
      if (e == nullptr) return bad(absl::StrCat("enum ", f->enum_type()->full_name()));
      rep ? r->AddEnumValue(m, f, e->number()) : r->SetEnumValue(m, f, e->number());
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_STRING: {
      std::string x;
      if (f->type() == pb::FieldDescriptor::TYPE_BYTES) {
        if (!absl::WebSafeBase64Unescape(v, &x) && !absl::Base64Unescape(v, &x)) {
          return bad("bytes: base64");
        }
      } else {
        if (!IsValidUtf8(v)) return bad("string: not UTF-8");
        x = std::string(v);
      }
      rep ? r->AddString(m, f, std::move(x)) : r->SetString(m, f, std::move(x));
      return absl::OkStatus();
    }
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
  return bad("not a scalar");
}

// Sets a well-known message type (Timestamp, Duration, FieldMask, wrappers) from its text form.
// Works for generated and dynamic messages alike (everything goes through reflection).
absl::Status SetWellKnown(pb::Message* parent, const pb::FieldDescriptor* f, absl::string_view v,
                          absl::string_view reason) {
  const pb::Reflection* r = parent->GetReflection();
  const pb::Descriptor* d = f->message_type();
  pb::Message* sub = f->is_repeated() ? r->AddMessage(parent, f) : r->MutableMessage(parent, f);
  const pb::Reflection* sr = sub->GetReflection();
  const std::string& type = d->full_name();
  auto bad = [&](absl::string_view what) {
    return BadRequest(reason, absl::StrCat("invalid value for field \"", f->name(), "\" (", what,
                                           "): \"", v, "\""));
  };
  if (type == "google.protobuf.Timestamp" || type == "google.protobuf.Duration") {
    int64_t seconds;
    int32_t nanos;
    if (type == "google.protobuf.Timestamp") {
      pb::Timestamp ts;
      if (!pb::util::TimeUtil::FromString(std::string(v), &ts)) return bad("RFC 3339 timestamp");
      seconds = ts.seconds();
      nanos = ts.nanos();
    } else {
      pb::Duration du;
      if (!pb::util::TimeUtil::FromString(std::string(v), &du)) return bad("duration like 3.5s");
      seconds = du.seconds();
      nanos = du.nanos();
    }
    sr->SetInt64(sub, d->FindFieldByName("seconds"), seconds);
    sr->SetInt32(sub, d->FindFieldByName("nanos"), nanos);
    return absl::OkStatus();
  }
  if (type == "google.protobuf.FieldMask") {
    if (!IsValidUtf8(v)) return bad("field mask: not UTF-8");
    const pb::FieldDescriptor* paths = d->FindFieldByName("paths");
    for (absl::string_view p : absl::StrSplit(v, ',', absl::SkipEmpty())) {
      sr->AddString(sub, paths, std::string(absl::StripAsciiWhitespace(p)));
    }
    return absl::OkStatus();
  }
  const pb::FieldDescriptor* value = d->FindFieldByName("value");
  if (value == nullptr || value->is_repeated()) return bad("not a well-known type");
  return SetScalar(sub, value, v, reason);
}

const pb::FieldDescriptor* FindFieldByAnyName(const pb::Descriptor* d, absl::string_view name) {
  const pb::FieldDescriptor* f = d->FindFieldByName(std::string(name));
  if (f != nullptr) return f;
  for (int i = 0; i < d->field_count(); ++i) {
    if (d->field(i)->json_name() == name) return d->field(i);
  }
  return nullptr;
}

// Rejects setting `f` when another member of its oneof is already set.
absl::Status CheckOneof(const pb::Message& m, const pb::FieldDescriptor* f,
                        absl::string_view reason) {
  const pb::OneofDescriptor* oneof = f->real_containing_oneof();
  if (oneof == nullptr) return absl::OkStatus();
  const pb::FieldDescriptor* set = m.GetReflection()->GetOneofFieldDescriptor(m, oneof);
  if (set != nullptr && set != f) {
    return BadRequest(reason, absl::StrCat("fields \"", set->name(), "\" and \"", f->name(),
                                           "\" belong to the same oneof"));
  }
  return absl::OkStatus();
}

bool CoversOrInside(absl::string_view bound, absl::string_view field) {
  return field == bound || absl::StartsWith(field, absl::StrCat(bound, ".")) ||
         absl::StartsWith(bound, absl::StrCat(field, "."));
}

}  // namespace

absl::Status ParseJsonInto(absl::string_view json, pb::Message* m) {
  // protobuf's parser takes trailing commas and keeps the last of duplicate keys: refuse both.
  if (absl::Status strict = CheckStrictJson(json); !strict.ok()) return strict;
  pb::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  options.case_insensitive_enum_parsing = false;
  pb::util::Status st =
      pb::util::JsonStringToMessage(pb::StringPiece(json.data(), json.size()), m, options);
  if (!st.ok()) {
    return BadRequest(
        "INVALID_BODY",
        absl::StrCat("invalid JSON body: ", std::string(st.message().data(), st.message().size())));
  }
  return absl::OkStatus();
}

absl::Status SetPathVariable(pb::Message* request,
                             const std::vector<const pb::FieldDescriptor*>& chain,
                             absl::string_view value) {
  pb::Message* m = request;
  for (size_t k = 0; k + 1 < chain.size(); ++k) {
    m = m->GetReflection()->MutableMessage(m, chain[k]);
  }
  if (absl::Status st = CheckOneof(*m, chain.back(), "INVALID_PATH_PARAMETER"); !st.ok()) {
    return st;
  }
  return SetScalar(m, chain.back(), value, "INVALID_PATH_PARAMETER");
}

absl::Status SetQueryParameters(pb::Message* request,
                                const std::vector<std::pair<std::string, std::string>>& query,
                                const QueryBinding& binding) {
  std::set<std::string> seen;
  for (const std::pair<std::string, std::string>& param : query) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture those in lambdas.
    const std::string& key = param.first;
    const std::string& value = param.second;
    if (std::find(binding.ignored.begin(), binding.ignored.end(), key) != binding.ignored.end()) {
      continue;
    }
    auto bad = [&](absl::string_view what) {
      return BadRequest("INVALID_QUERY_PARAMETER",
                        absl::StrCat("query parameter \"", key, "\": ", what));
    };
    if (binding.body_is_message) return bad("not accepted, the request body carries every field");
    pb::Message* m = request;
    std::string canonical;
    const pb::FieldDescriptor* f = nullptr;
    std::vector<absl::string_view> parts = absl::StrSplit(key, '.');
    for (size_t i = 0; i < parts.size(); ++i) {
      f = FindFieldByAnyName(m->GetDescriptor(), parts[i]);
      if (f == nullptr) return bad("no such field");
      absl::StrAppend(&canonical, i == 0 ? "" : ".", f->name());
      if (i + 1 == parts.size()) break;
      if (f->is_repeated() || f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) {
        return bad(absl::StrCat("\"", f->name(), "\" is not a singular message field"));
      }
      if (absl::Status st = CheckOneof(*m, f, "INVALID_QUERY_PARAMETER"); !st.ok()) return st;
      m = m->GetReflection()->MutableMessage(m, f);
    }
    for (const std::string& bound : binding.path_fields) {
      if (CoversOrInside(bound, canonical)) return bad("the field is bound by the path");
    }
    if (binding.body_field != nullptr && CoversOrInside(binding.body_field->name(), canonical)) {
      return bad("the field is bound by the body");
    }
    if (f->is_map()) return bad("map fields cannot be set from the query");
    if (!f->is_repeated() && !seen.insert(canonical).second) {
      return bad("given more than once for a non-repeated field");
    }
    if (absl::Status st = CheckOneof(*m, f, "INVALID_QUERY_PARAMETER"); !st.ok()) return st;
    absl::Status st;
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (!IsWellKnownLeaf(f->message_type())) {
        return bad("a message field; set its fields with dotted names");
      }
      st = SetWellKnown(m, f, value, "INVALID_QUERY_PARAMETER");
    } else {
      st = SetScalar(m, f, value, "INVALID_QUERY_PARAMETER");
    }
    if (!st.ok()) return st;
  }
  return absl::OkStatus();
}

}  // namespace hh::rest
