#include "server/rest/router.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "google/api/annotations.pb.h"
#include "google/api/http.pb.h"
#include "google/protobuf/any.pb.h"
#include "google/protobuf/duration.pb.h"
#include "google/protobuf/timestamp.pb.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/time_util.h"
#include "hitchhike/v1/common.pb.h"
#include "server/common/proto_json.h"
#include "server/rest/errors.h"

namespace hh::rest {
namespace {

namespace pb = google::protobuf;

constexpr size_t kMaxErrorMessageBytes = 4096;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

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

bool IsValidUtf8(absl::string_view s) {
  for (size_t i = 0; i < s.size();) {
    size_t len = Utf8SequenceLength(s, i);
    if (len == 0) return false;
    i += len;
  }
  return true;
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

absl::Status BadRequest(absl::string_view reason, absl::string_view message) {
  return WithErrorInfo(absl::InvalidArgumentError(SanitizeUtf8(message)), std::string(reason));
}

bool IsIdentifier(absl::string_view s) {
  if (s.empty() || absl::ascii_isdigit(s[0])) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return absl::ascii_isalnum(c) || c == '_'; });
}

class TemplateParser {
 public:
  explicit TemplateParser(absl::string_view s) : s_(s) {}

  absl::StatusOr<PathTemplate> Parse() {
    PathTemplate t;
    t.source = std::string(s_);
    if (s_.empty() || s_[0] != '/') return Error("must start with '/'");
    pos_ = 1;
    if (absl::Status st = ParseSegments(&t, /*in_variable=*/false); !st.ok()) return st;
    if (pos_ < s_.size() && s_[pos_] == ':') {
      ++pos_;
      t.verb = ParseLiteral();
      if (t.verb.empty()) return Error("empty verb");
    }
    if (pos_ != s_.size()) return Error(absl::StrCat("unexpected '", s_.substr(pos_, 1), "'"));
    int multi = 0;
    for (const PathTemplate::Segment& seg : t.segments) {
      multi += seg.kind == PathTemplate::Kind::kMulti;
    }
    if (multi > 1) return Error("more than one '**'");
    std::set<std::string> names;
    for (const PathTemplate::Variable& v : t.variables) {
      if (!names.insert(absl::StrJoin(v.field_path, ".")).second) {
        return Error("a field is bound twice");
      }
    }
    return t;
  }

 private:
  absl::Status Error(absl::string_view what) const {
    return absl::InvalidArgumentError(
        absl::StrCat("bad path template \"", s_, "\" at offset ", pos_, ": ", what));
  }

  bool AtEnd() const { return pos_ >= s_.size(); }

  std::string ParseLiteral() {
    size_t start = pos_;
    while (!AtEnd() && !absl::StrContains("/:{}*=?# ", s_[pos_])) ++pos_;
    return std::string(s_.substr(start, pos_ - start));
  }

  absl::Status ParseSegments(PathTemplate* t, bool in_variable) {
    while (true) {
      if (absl::Status st = ParseSegment(t, in_variable); !st.ok()) return st;
      if (AtEnd()) return absl::OkStatus();
      char c = s_[pos_];
      if (c == '/') {
        ++pos_;
        continue;
      }
      if (c == ':' || (in_variable && c == '}')) return absl::OkStatus();
      return Error(absl::StrCat("unexpected '", s_.substr(pos_, 1), "'"));
    }
  }

  absl::Status ParseSegment(PathTemplate* t, bool in_variable) {
    if (s_.substr(pos_, 2) == "**") {
      pos_ += 2;
      t->segments.push_back({PathTemplate::Kind::kMulti, ""});
      return absl::OkStatus();
    }
    if (!AtEnd() && s_[pos_] == '*') {
      ++pos_;
      t->segments.push_back({PathTemplate::Kind::kSingle, ""});
      return absl::OkStatus();
    }
    if (!AtEnd() && s_[pos_] == '{') {
      if (in_variable) return Error("nested variable");
      return ParseVariable(t);
    }
    std::string literal = ParseLiteral();
    if (literal.empty()) return Error("empty segment");
    t->segments.push_back({PathTemplate::Kind::kLiteral, std::move(literal)});
    return absl::OkStatus();
  }

  absl::Status ParseVariable(PathTemplate* t) {
    ++pos_;  // '{'
    size_t start = pos_;
    while (!AtEnd() && (absl::ascii_isalnum(s_[pos_]) || s_[pos_] == '_' || s_[pos_] == '.')) {
      ++pos_;
    }
    PathTemplate::Variable v;
    for (absl::string_view part : absl::StrSplit(s_.substr(start, pos_ - start), '.')) {
      if (!IsIdentifier(part)) return Error("bad field path");
      v.field_path.emplace_back(part);
    }
    v.begin = static_cast<int>(t->segments.size());
    if (!AtEnd() && s_[pos_] == '=') {
      ++pos_;
      if (absl::Status st = ParseSegments(t, /*in_variable=*/true); !st.ok()) return st;
    } else {
      t->segments.push_back({PathTemplate::Kind::kSingle, ""});
    }
    if (AtEnd() || s_[pos_] != '}') return Error("expected '}'");
    ++pos_;
    v.end = static_cast<int>(t->segments.size());
    v.multi_segment = v.end - v.begin > 1;
    for (int i = v.begin; i < v.end; ++i) {
      if (t->segments[i].kind == PathTemplate::Kind::kMulti) v.multi_segment = true;
    }
    t->variables.push_back(std::move(v));
    return absl::OkStatus();
  }

  absl::string_view s_;
  size_t pos_ = 0;
};

// Decoding that cannot fail on input SplitRequestPath accepted.
std::string DecodeValidated(absl::string_view s, bool keep_encoded_slash) {
  absl::StatusOr<std::string> d = PercentDecode(s, /*plus_is_space=*/false, keep_encoded_slash);
  return d.ok() ? *std::move(d) : std::string(s);
}

// ---- Filling request messages ----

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

absl::Status ParseJsonInto(absl::string_view json, pb::Message* m) {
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

std::string MethodRouteName(absl::string_view http_method, absl::string_view tmpl) {
  return absl::StrCat(http_method, " ", tmpl);
}

}  // namespace

// ---- Public helpers ----

absl::StatusOr<std::string> PercentDecode(absl::string_view s, bool plus_is_space,
                                          bool keep_encoded_slash) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '%') {
      int hi = i + 2 < s.size() ? HexValue(s[i + 1]) : -1;
      int lo = i + 2 < s.size() ? HexValue(s[i + 2]) : -1;
      if (hi < 0 || lo < 0) {
        return absl::InvalidArgumentError("malformed percent-encoding");
      }
      char decoded = static_cast<char>(hi * 16 + lo);
      if (keep_encoded_slash && decoded == '/') {
        out.append(s.data() + i, 3);
      } else {
        out.push_back(decoded);
      }
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(c);
    }
  }
  return out;
}

absl::StatusOr<std::vector<std::pair<std::string, std::string>>> ParseQueryString(
    absl::string_view query) {
  std::vector<std::pair<std::string, std::string>> out;
  for (absl::string_view part : absl::StrSplit(query, '&', absl::SkipEmpty())) {
    size_t eq = part.find('=');
    absl::string_view name = part.substr(0, eq);
    absl::string_view value = eq == absl::string_view::npos ? "" : part.substr(eq + 1);
    absl::StatusOr<std::string> n = PercentDecode(name, /*plus_is_space=*/true);
    if (!n.ok()) return n.status();
    absl::StatusOr<std::string> v = PercentDecode(value, /*plus_is_space=*/true);
    if (!v.ok()) return v.status();
    out.emplace_back(*std::move(n), *std::move(v));
  }
  return out;
}

absl::StatusOr<PathTemplate> ParsePathTemplate(absl::string_view source) {
  return TemplateParser(source).Parse();
}

absl::StatusOr<SplitPath> SplitRequestPath(absl::string_view path) {
  if (path.empty() || path[0] != '/') {
    return absl::InvalidArgumentError("the request path must start with '/'");
  }
  for (size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '%' &&
        (i + 2 >= path.size() || HexValue(path[i + 1]) < 0 || HexValue(path[i + 2]) < 0)) {
      return absl::InvalidArgumentError("malformed percent-encoding in the request path");
    }
  }
  SplitPath out;
  out.segments = absl::StrSplit(path.substr(1), '/');
  std::string& last = out.segments.back();
  size_t colon = last.rfind(':');
  if (colon != std::string::npos) {
    out.verb = last.substr(colon + 1);
    last.resize(colon);
  }
  return out;
}

std::optional<std::vector<std::pair<std::string, std::string>>> MatchPathTemplate(
    const PathTemplate& tmpl, const SplitPath& path) {
  const int n_t = static_cast<int>(tmpl.segments.size());
  const int n_p = static_cast<int>(path.segments.size());
  int multi = -1;
  for (int i = 0; i < n_t; ++i) {
    if (tmpl.segments[i].kind == PathTemplate::Kind::kMulti) multi = i;
  }
  if (multi < 0 ? n_p != n_t : n_p < n_t - 1) return std::nullopt;
  if (DecodeValidated(path.verb, false) != tmpl.verb) return std::nullopt;
  // start[i]: the first path segment template segment i matches; "**" takes the slack.
  std::vector<int> start(n_t + 1);
  int p = 0;
  for (int i = 0; i < n_t; ++i) {
    start[i] = p;
    p += i == multi ? n_p - (n_t - 1) : 1;
  }
  start[n_t] = p;
  for (int i = 0; i < n_t; ++i) {
    const PathTemplate::Segment& seg = tmpl.segments[i];
    const std::string& raw = path.segments[start[i]];
    if (seg.kind == PathTemplate::Kind::kLiteral) {
      if (DecodeValidated(raw, false) != seg.literal) return std::nullopt;
    } else if (seg.kind == PathTemplate::Kind::kSingle) {
      if (raw.empty()) return std::nullopt;
    }
  }
  std::vector<std::pair<std::string, std::string>> bindings;
  for (const PathTemplate::Variable& v : tmpl.variables) {
    std::string value;
    for (int s = start[v.begin]; s < start[v.end]; ++s) {
      if (s > start[v.begin]) value.push_back('/');
      value += DecodeValidated(path.segments[s], v.multi_segment);
    }
    bindings.emplace_back(absl::StrJoin(v.field_path, "."), std::move(value));
  }
  return bindings;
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
    info.set_reason(SanitizeUtf8(given->reason()));
    info.set_domain(SanitizeUtf8(given->domain()));
    for (const auto& [k, v] : given->metadata()) {
      (*info.mutable_metadata())[SanitizeUtf8(k)] = SanitizeUtf8(v);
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

// ---- Router ----

struct Router::Route {
  const pb::MethodDescriptor* method = nullptr;
  const pb::Message* request_prototype = nullptr;
  const pb::Message* response_prototype = nullptr;
  Handler handler;
};

struct Router::Binding {
  std::string http_method;
  PathTemplate tmpl;
  std::string route_name;
  // "" (no body), "*" (whole message) or a top-level message field.
  std::string body;
  const pb::FieldDescriptor* body_field = nullptr;
  const pb::FieldDescriptor* response_body_field = nullptr;
  // Parallel to tmpl.variables: the field chain of each variable.
  std::vector<std::vector<const pb::FieldDescriptor*>> variable_fields;
  std::vector<std::string> variable_names;  // Dotted proto names.
  int order = 0;
  int multi_count = 0;
  int literal_count = 0;
  std::shared_ptr<const Route> route;
};

Router::Router() = default;
Router::Router(RouterOptions options) : options_(std::move(options)) {}
Router::~Router() = default;

absl::Status Router::AddMethod(const pb::MethodDescriptor* method, Handler handler) {
  if (method == nullptr) return absl::InvalidArgumentError("null method");
  if (!handler) {
    return absl::InvalidArgumentError(absl::StrCat(method->full_name(), ": empty handler"));
  }
  if (!method->options().HasExtension(google::api::http)) {
    return absl::InvalidArgumentError(
        absl::StrCat(method->full_name(), " has no google.api.http option"));
  }
  const google::api::HttpRule& top = method->options().GetExtension(google::api::http);
  std::vector<const google::api::HttpRule*> rules = {&top};
  for (const google::api::HttpRule& extra : top.additional_bindings()) rules.push_back(&extra);

  auto prototype = [this](const pb::Descriptor* d) -> const pb::Message* {
    if (d->file()->pool() == pb::DescriptorPool::generated_pool()) {
      if (const pb::Message* p = pb::MessageFactory::generated_factory()->GetPrototype(d)) {
        return p;
      }
    }
    return dynamic_factory_.GetPrototype(d);
  };
  auto route = std::make_shared<Route>();
  route->method = method;
  route->request_prototype = prototype(method->input_type());
  route->response_prototype = prototype(method->output_type());
  route->handler = std::move(handler);
  if (route->request_prototype == nullptr || route->response_prototype == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(method->full_name(), ": no message factory"));
  }

  const pb::Descriptor* in = method->input_type();
  std::vector<std::unique_ptr<Binding>> added;
  for (const google::api::HttpRule* rule : rules) {
    auto b = std::make_unique<Binding>();
    std::string path;
    switch (rule->pattern_case()) {
      case google::api::HttpRule::kGet:
        b->http_method = "GET";
        path = rule->get();
        break;
      case google::api::HttpRule::kPut:
        b->http_method = "PUT";
        path = rule->put();
        break;
      case google::api::HttpRule::kPost:
        b->http_method = "POST";
        path = rule->post();
        break;
      case google::api::HttpRule::kDelete:
        b->http_method = "DELETE";
        path = rule->delete_();
        break;
      case google::api::HttpRule::kPatch:
        b->http_method = "PATCH";
        path = rule->patch();
        break;
      case google::api::HttpRule::kCustom:
        b->http_method = rule->custom().kind();
        path = rule->custom().path();
        break;
      default:
        break;
    }
    auto error = [&](absl::string_view what) {
      return absl::InvalidArgumentError(
          absl::StrCat(method->full_name(), " (", b->http_method, " ", path, "): ", what));
    };
    if (b->http_method.empty()) return error("no HTTP method in the google.api.http rule");
    absl::StatusOr<PathTemplate> tmpl = ParsePathTemplate(path);
    if (!tmpl.ok()) return error(tmpl.status().message());
    b->tmpl = *std::move(tmpl);
    for (const PathTemplate::Variable& v : b->tmpl.variables) {
      std::vector<const pb::FieldDescriptor*> chain;
      const pb::Descriptor* d = in;
      for (size_t i = 0; i < v.field_path.size(); ++i) {
        const pb::FieldDescriptor* f = d == nullptr ? nullptr : d->FindFieldByName(v.field_path[i]);
        if (f == nullptr) return error(absl::StrCat("no field \"", v.field_path[i], "\""));
        if (f->is_repeated()) return error(absl::StrCat("field \"", f->name(), "\" is repeated"));
        const bool last = i + 1 == v.field_path.size();
        if (last == (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE)) {
          return error(absl::StrCat("field \"", f->name(), "\" has the wrong type for a path"));
        }
        chain.push_back(f);
        d = f->message_type();
      }
      b->variable_fields.push_back(std::move(chain));
      b->variable_names.push_back(absl::StrJoin(v.field_path, "."));
    }
    b->body = rule->body();
    if (!b->body.empty() && b->body != "*") {
      b->body_field = in->FindFieldByName(b->body);
      if (b->body_field == nullptr || b->body_field->is_repeated() ||
          b->body_field->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) {
        return error(absl::StrCat("body \"", b->body, "\" is not a singular message field"));
      }
    }
    if (!rule->response_body().empty()) {
      b->response_body_field = method->output_type()->FindFieldByName(rule->response_body());
      if (b->response_body_field == nullptr || b->response_body_field->is_repeated() ||
          b->response_body_field->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) {
        return error(absl::StrCat("response_body \"", rule->response_body(),
                                  "\" is not a singular message field"));
      }
    }
    for (const PathTemplate::Segment& seg : b->tmpl.segments) {
      b->multi_count += seg.kind == PathTemplate::Kind::kMulti;
      b->literal_count += seg.kind == PathTemplate::Kind::kLiteral;
    }
    b->route_name = MethodRouteName(b->http_method, path);
    b->route = route;
    added.push_back(std::move(b));
  }
  for (auto& b : added) {
    b->order = static_cast<int>(bindings_.size());
    bindings_.push_back(std::move(b));
  }
  std::stable_sort(bindings_.begin(), bindings_.end(), [](const auto& a, const auto& b) {
    if (a->multi_count != b->multi_count) return a->multi_count < b->multi_count;
    if (a->literal_count != b->literal_count) return a->literal_count > b->literal_count;
    return a->order < b->order;
  });
  routes_.push_back(std::move(route));
  return absl::OkStatus();
}

absl::Status Router::AddServiceMethods(
    const pb::ServiceDescriptor* service,
    const std::function<Handler(const pb::MethodDescriptor*)>& make_handler) {
  if (service == nullptr) return absl::InvalidArgumentError("null service");
  for (int i = 0; i < service->method_count(); ++i) {
    const pb::MethodDescriptor* m = service->method(i);
    if (!m->options().HasExtension(google::api::http)) continue;
    Handler h = make_handler(m);
    if (!h) continue;
    if (absl::Status st = AddMethod(m, std::move(h)); !st.ok()) return st;
  }
  return absl::OkStatus();
}

std::vector<Router::RouteInfo> Router::Routes() const {
  std::vector<RouteInfo> out;
  for (const auto& b : bindings_) out.push_back({b->http_method, b->tmpl.source, b->route->method});
  return out;
}

RestResponse Router::Handle(const RestRequest& request, std::string* route) const {
  if (route != nullptr) *route = "unmatched";
  try {
    return HandleUnsafe(request, route);
  } catch (const std::exception& e) {
    return ErrorResponse(
        WithErrorInfo(absl::InternalError(absl::StrCat("internal error: ", e.what())), "INTERNAL"));
  } catch (...) {
    return ErrorResponse(WithErrorInfo(absl::InternalError("internal error"), "INTERNAL"));
  }
}

RestResponse Router::HandleUnsafe(const RestRequest& request, std::string* route) const {
  absl::StatusOr<SplitPath> split = SplitRequestPath(request.path);
  if (!split.ok()) {
    return ErrorResponse(WithErrorInfo(split.status(), "INVALID_PATH"));
  }
  const Binding* match = nullptr;
  std::vector<std::pair<std::string, std::string>> vars;
  std::set<std::string> allowed;
  for (const auto& b : bindings_) {
    if (match != nullptr && b->http_method != request.method) continue;
    std::optional<std::vector<std::pair<std::string, std::string>>> m =
        MatchPathTemplate(b->tmpl, *split);
    if (!m.has_value()) continue;
    allowed.insert(b->http_method);
    if (match == nullptr && b->http_method == request.method) {
      match = b.get();
      vars = *std::move(m);
    }
  }
  if (match == nullptr) {
    if (!allowed.empty()) {
      std::string allow = absl::StrJoin(allowed, ", ");
      RestResponse resp = ErrorResponse(
          WithErrorInfo(absl::UnimplementedError(absl::StrCat("method ", request.method,
                                                              " is not allowed on this path")),
                        "METHOD_NOT_ALLOWED", {{"allow", allow}}),
          405);
      resp.headers.emplace_back("Allow", allow);
      return resp;
    }
    return ErrorResponse(
        WithErrorInfo(absl::NotFoundError("no route matches the request path"), "ROUTE_NOT_FOUND"));
  }
  if (route != nullptr) *route = match->route_name;
  return Dispatch(*match, vars, request);
}

RestResponse Router::Dispatch(const Binding& b,
                              const std::vector<std::pair<std::string, std::string>>& vars,
                              const RestRequest& request) const {
  const Route& route = *b.route;
  std::unique_ptr<pb::Message> in(route.request_prototype->New());

  // 1. Body.
  const bool blank_body = absl::StripAsciiWhitespace(request.body).empty();
  if (b.body == "*") {
    if (!blank_body) {
      if (absl::Status st = ParseJsonInto(request.body, in.get()); !st.ok()) {
        return ErrorResponse(st);
      }
    }
  } else if (b.body_field != nullptr) {
    if (!blank_body) {
      pb::Message* sub = in->GetReflection()->MutableMessage(in.get(), b.body_field);
      if (absl::Status st = ParseJsonInto(request.body, sub); !st.ok()) return ErrorResponse(st);
    }
  } else if (!blank_body) {
    return ErrorResponse(BadRequest(
        "INVALID_BODY", absl::StrCat(b.http_method, " ", b.tmpl.source, " takes no request body")));
  }

  // 2. Path variables (they win over the body).
  for (size_t i = 0; i < vars.size(); ++i) {
    const std::vector<const pb::FieldDescriptor*>& chain = b.variable_fields[i];
    pb::Message* m = in.get();
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      m = m->GetReflection()->MutableMessage(m, chain[k]);
    }
    if (absl::Status st = CheckOneof(*m, chain.back(), "INVALID_PATH_PARAMETER"); !st.ok()) {
      return ErrorResponse(st);
    }
    if (absl::Status st = SetScalar(m, chain.back(), vars[i].second, "INVALID_PATH_PARAMETER");
        !st.ok()) {
      return ErrorResponse(st);
    }
  }

  // 3. Query parameters.
  std::set<std::string> seen;
  for (const std::pair<std::string, std::string>& param : request.query) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture those in lambdas.
    const std::string& key = param.first;
    const std::string& value = param.second;
    if (std::find(options_.ignored_query_parameters.begin(),
                  options_.ignored_query_parameters.end(),
                  key) != options_.ignored_query_parameters.end()) {
      continue;
    }
    auto bad = [&](absl::string_view what) {
      return ErrorResponse(BadRequest("INVALID_QUERY_PARAMETER",
                                      absl::StrCat("query parameter \"", key, "\": ", what)));
    };
    if (b.body == "*") return bad("not accepted, the request body carries every field");
    pb::Message* m = in.get();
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
      if (absl::Status st = CheckOneof(*m, f, "INVALID_QUERY_PARAMETER"); !st.ok()) {
        return ErrorResponse(st);
      }
      m = m->GetReflection()->MutableMessage(m, f);
    }
    for (const std::string& bound : b.variable_names) {
      if (CoversOrInside(bound, canonical)) return bad("the field is bound by the path");
    }
    if (b.body_field != nullptr && CoversOrInside(b.body_field->name(), canonical)) {
      return bad("the field is bound by the body");
    }
    if (f->is_map()) return bad("map fields cannot be set from the query");
    if (!f->is_repeated() && !seen.insert(canonical).second) {
      return bad("given more than once for a non-repeated field");
    }
    if (absl::Status st = CheckOneof(*m, f, "INVALID_QUERY_PARAMETER"); !st.ok()) {
      return ErrorResponse(st);
    }
    absl::Status st;
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (!IsWellKnownLeaf(f->message_type())) {
        return bad("a message field; set its fields with dotted names");
      }
      st = SetWellKnown(m, f, value, "INVALID_QUERY_PARAMETER");
    } else {
      st = SetScalar(m, f, value, "INVALID_QUERY_PARAMETER");
    }
    if (!st.ok()) return ErrorResponse(st);
  }

  // 4. The handler.
  std::unique_ptr<pb::Message> out(route.response_prototype->New());
  absl::Status st = route.handler(request, *in, out.get());
  if (!st.ok()) return ErrorResponse(st);
  const pb::Message* printed = out.get();
  if (b.response_body_field != nullptr) {
    printed = &out->GetReflection()->GetMessage(*out, b.response_body_field);
  }
  RestResponse resp;
  if (absl::Status printed_ok = MessageToJson(*printed, &resp.body); !printed_ok.ok()) {
    return ErrorResponse(WithErrorInfo(
        absl::InternalError(absl::StrCat("rendering the response failed: ", printed_ok.message())),
        "RESPONSE_RENDERING"));
  }
  return resp;
}

}  // namespace hh::rest
