#include "server/transport/rest/http_request_reader.h"

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/string.hpp>
#include <iterator>
#include <limits>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "server/serving/errors.h"
#include "server/transport/rest/error_response.h"
#include "server/transport/rest/http_beast.h"
#include "server/transport/rest/path_template.h"

namespace hh::rest {

namespace beast = boost::beast;
namespace http = boost::beast::http;

RestResponse Refusal(int status, absl::string_view reason, absl::string_view message) {
  absl::Status s;
  switch (status) {
    case 413:
    case 429:
    case 431:
      s = absl::ResourceExhaustedError(message);
      break;
    case 503:
      s = absl::UnavailableError(message);
      break;
    default:
      s = absl::InvalidArgumentError(message);
      break;
  }
  RestResponse r = ErrorResponse(WithErrorInfo(s, std::string(reason)), status);
  if (status == 429 || status == 503) r.headers.emplace_back("Retry-After", "1");
  return r;
}

void ConfigureParser(const HttpLimits& limits, BeastParser* parser) {
  parser->header_limit(static_cast<std::uint32_t>(
      std::min<size_t>(limits.max_header_bytes, std::numeric_limits<std::uint32_t>::max())));
  parser->body_limit(static_cast<std::uint64_t>(limits.max_body_bytes));
}

std::optional<RestResponse> CheckHeader(const BeastParser& parser, const HttpLimits& limits) {
  const BeastRequest& req = parser.get();
  auto auth = req.equal_range(http::field::authorization);
  if (std::distance(auth.first, auth.second) > 1) {
    return Refusal(400, "DUPLICATE_AUTHORIZATION", "more than one Authorization header");
  }
  if (auto length = parser.content_length(); length && *length > limits.max_body_bytes) {
    return Refusal(413, "REQUEST_TOO_LARGE",
                   absl::StrCat("request body larger than ", limits.max_body_bytes, " bytes"));
  }
  return std::nullopt;
}

RestResponse ResponseForReadError(const beast::error_code& ec, const HttpLimits& limits) {
  if (ec == http::error::body_limit) {
    return Refusal(413, "REQUEST_TOO_LARGE",
                   absl::StrCat("request body larger than ", limits.max_body_bytes, " bytes"));
  }
  if (ec == http::error::header_limit) {
    return Refusal(431, "REQUEST_HEADER_TOO_LARGE",
                   absl::StrCat("request header larger than ", limits.max_header_bytes, " bytes"));
  }
  return Refusal(400, "MALFORMED_REQUEST", absl::StrCat("malformed HTTP request: ", ec.message()));
}

bool WantsContinue(const BeastParser& parser) {
  return beast::iequals(parser.get()[http::field::expect], "100-continue");
}

std::string AuthorizationKey(const BeastRequest& request) {
  return std::string(request[http::field::authorization]);
}

absl::StatusOr<RestRequest> ToRestRequest(BeastRequest& request, const std::string& peer) {
  RestRequest r;
  r.method = request.method() == http::verb::head ? "GET" : std::string(request.method_string());
  const absl::string_view target(request.target().data(), request.target().size());
  const size_t q = target.find('?');
  r.path = std::string(target.substr(0, q));
  absl::StatusOr<std::vector<std::pair<std::string, std::string>>> query =
      ParseQueryString(q == absl::string_view::npos ? "" : target.substr(q + 1));
  if (!query.ok()) return query.status();
  r.query = *std::move(query);
  for (const auto& field : request) {
    r.headers.emplace_back(absl::AsciiStrToLower(absl::string_view(field.name_string().data(),
                                                                   field.name_string().size())),
                           std::string(field.value()));
  }
  r.body = std::move(request.body());
  r.peer = peer;
  return r;
}

ParsedHttpRequest ParseHttpRequest(absl::string_view bytes, const HttpLimits& limits,
                                   const std::string& peer) {
  ParsedHttpRequest out;
  BeastParser parser;
  ConfigureParser(limits, &parser);
  parser.eager(true);
  beast::error_code ec;
  size_t used = 0;
  bool checked = false;
  while (!parser.is_done()) {
    const size_t n =
        parser.put(boost::asio::const_buffer(bytes.data() + used, bytes.size() - used), ec);
    used += n;
    const bool need_more = ec == http::error::need_more;
    if (ec && !need_more) {
      out.outcome = ParsedHttpRequest::Outcome::kRejected;
      out.rejection = ResponseForReadError(ec, limits);
      out.consumed = used;
      return out;
    }
    if (parser.is_header_done() && !checked) {
      checked = true;
      if (std::optional<RestResponse> bad = CheckHeader(parser, limits)) {
        out.outcome = ParsedHttpRequest::Outcome::kRejected;
        out.rejection = *std::move(bad);
        out.consumed = used;
        return out;
      }
    }
    if (need_more || n == 0) break;
  }
  out.consumed = used;
  if (!parser.is_done()) return out;  // kIncomplete
  BeastRequest request = parser.release();
  out.keep_alive = request.keep_alive();
  absl::StatusOr<RestRequest> r = ToRestRequest(request, peer);
  if (!r.ok()) {
    out.outcome = ParsedHttpRequest::Outcome::kRejected;
    out.rejection = ErrorResponse(WithErrorInfo(r.status(), "INVALID_QUERY_PARAMETER"));
    return out;
  }
  out.outcome = ParsedHttpRequest::Outcome::kComplete;
  out.request = *std::move(r);
  return out;
}

}  // namespace hh::rest
