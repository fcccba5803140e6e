// google.api.http path templates: parsing, splitting request paths and matching them.
//
// Contract:
// - ParsePathTemplate accepts the google/api/http.proto grammar ("/" segments of literals, "*",
//   "**" and {field.path} or {field.path=segments} variables, then an optional ":verb"). It
//   returns InvalidArgument for anything else, for more than one "**" and for a field bound twice.
// - Path rules (google/api/http.proto): segments are split on '/', the ":verb" is split from the
//   last segment only, and percent-decoding happens after splitting, so "%2F" never splits and
//   "%3A" never starts a verb. Single-segment variables ({x}, {x=*}) are fully decoded;
//   multi-segment ones ({x=a/*/b/*}, {x=**}) keep "%2F" as is. Invalid percent escapes are
//   InvalidArgument (the router answers 400).
// - Every function here is pure: no state, safe to call from many threads at once.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_PATH_TEMPLATE_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_PATH_TEMPLATE_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace hh::rest {

// A parsed google.api.http path template.
struct PathTemplate {
  enum class Kind { kLiteral, kSingle /* * */, kMulti /* ** */ };
  struct Segment {
    Kind kind = Kind::kLiteral;
    std::string literal;
  };
  struct Variable {
    std::vector<std::string> field_path;  // {a.b} -> {"a", "b"}
    int begin = 0;                        // Template segments [begin, end) it captures.
    int end = 0;
    bool multi_segment = false;  // More than one segment or "**": "%2F" is kept encoded.
  };
  std::string source;
  std::vector<Segment> segments;
  std::vector<Variable> variables;
  std::string verb;  // Without the ':'; empty when none.
};

absl::StatusOr<PathTemplate> ParsePathTemplate(absl::string_view source);

// A request path split into raw segments and verb (see the path rules above).
struct SplitPath {
  std::vector<std::string> segments;  // Still percent-encoded.
  std::string verb;                   // Still percent-encoded; empty when none.
};
// InvalidArgument unless the path starts with '/' and every '%' starts a valid escape.
absl::StatusOr<SplitPath> SplitRequestPath(absl::string_view path);

// Variable bindings (dotted field path, decoded value) when `path` matches `tmpl`.
std::optional<std::vector<std::pair<std::string, std::string>>> MatchPathTemplate(
    const PathTemplate& tmpl, const SplitPath& path);

// Decodes %XX escapes (and '+' as space when plus_is_space); keeps "%2F"/"%2f" encoded when
// keep_encoded_slash. InvalidArgument on a malformed escape.
absl::StatusOr<std::string> PercentDecode(absl::string_view s, bool plus_is_space = false,
                                          bool keep_encoded_slash = false);

// Parses "a=1&b=x%20y&c" (no leading '?') into decoded pairs, '+' meaning space.
absl::StatusOr<std::vector<std::pair<std::string, std::string>>> ParseQueryString(
    absl::string_view query);

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_PATH_TEMPLATE_H_
