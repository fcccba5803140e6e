// Gzip for REST answers (gzip_body.h).
#include "server/transport/rest/gzip_body.h"

#include <zlib.h>

#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace hh::rest {

bool AcceptsGzip(const RestRequest& request) {
  for (const auto& [name, value] : request.headers) {
    if (name != "accept-encoding") continue;
    for (absl::string_view part : absl::StrSplit(value, ',')) {
      std::vector<absl::string_view> f = absl::StrSplit(part, ';');
      const absl::string_view coding = absl::StripAsciiWhitespace(f[0]);
      if (!absl::EqualsIgnoreCase(coding, "gzip") && coding != "*") continue;
      bool zero = false;
      for (size_t i = 1; i < f.size(); ++i) {
        absl::string_view p = absl::StripAsciiWhitespace(f[i]);
        if (absl::ConsumePrefix(&p, "q=") || absl::ConsumePrefix(&p, "Q=")) {
          zero = p == "0" || p == "0." || p == "0.0" || p == "0.00" || p == "0.000";
        }
      }
      if (!zero) return true;
    }
  }
  return false;
}

absl::StatusOr<std::string> Gzip(absl::string_view data, int level) {
  z_stream z{};
  // 15 window bits + 16: a gzip wrapper with a default header (no name, mtime 0).
  if (deflateInit2(&z, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return absl::InternalError("zlib deflateInit2 failed");
  }
  std::string out;
  out.resize(deflateBound(&z, static_cast<uLong>(data.size())) + 32);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  const size_t written = out.size() - z.avail_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) return absl::InternalError("zlib deflate did not finish");
  out.resize(written);
  return out;
}

}  // namespace hh::rest
