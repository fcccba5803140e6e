// The HTTP/1.1 request reading rules of the REST front end (http_server.h), on Boost.Beast's
// parser: the limits, the checks once a header is complete, the error responses for requests
// that are refused before any handler runs, and the conversion into a RestRequest.
//
// Contract:
// - A header (request line + fields) over max_header_bytes is refused with 431; a body over
//   max_body_bytes with 413, as soon as a Content-Length announces it (before any body byte is
//   read) or, for chunked bodies, as soon as the chunks pass the limit.
// - No Content-Length and no Transfer-Encoding means an empty body (a bodiless POST is fine);
//   Content-Type plays no part in any limit.
// - More than one Authorization header is refused with 400 (reason DUPLICATE_AUTHORIZATION): the
//   server never has to pick one of them.
// - Anything the parser rejects is 400 (reason MALFORMED_REQUEST). Every refusal has an AIP-193
//   body (error_response.h) and means the connection is closed after the response.
// - ParseHttpRequest runs these rules on bytes in memory (tests, the http_fuzz target): the same
//   parser configuration and checks that the server runs on a socket.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_REQUEST_READER_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_REQUEST_READER_H_

#include <cstddef>
#include <string>

#include "absl/strings/string_view.h"
#include "server/transport/rest/http_message.h"

namespace hh::rest {

struct HttpLimits {
  size_t max_header_bytes = 16 << 10;
  size_t max_body_bytes = 1 << 20;
};

struct ParsedHttpRequest {
  enum class Outcome { kComplete, kIncomplete, kRejected };
  Outcome outcome = Outcome::kIncomplete;
  RestRequest request;     // kComplete: the request as the Router sees it.
  RestResponse rejection;  // kRejected: the response the server sends before closing.
  bool keep_alive = false;
  size_t consumed = 0;  // Bytes of the input the parser used.
};

// Parses one request from the start of `bytes`.
ParsedHttpRequest ParseHttpRequest(absl::string_view bytes, const HttpLimits& limits,
                                   const std::string& peer = "127.0.0.1:1");

// The AIP-193 refusal of a request with HTTP `status` (e.g. 429, 503) and ErrorInfo `reason`.
RestResponse Refusal(int status, absl::string_view reason, absl::string_view message);

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_REQUEST_READER_H_
