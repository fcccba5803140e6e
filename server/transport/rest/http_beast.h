// Internal to the REST front end (http_server.cc, http_request_reader.cc): the Boost.Beast side
// of http_request_reader.h, shared by the socket sessions and ParseHttpRequest so that both run
// exactly the same rules. Nothing here throws.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_BEAST_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_BEAST_H_

#include <boost/beast/http.hpp>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "server/transport/rest/http_message.h"
#include "server/transport/rest/http_request_reader.h"

namespace hh::rest {

using BeastRequest = boost::beast::http::request<boost::beast::http::string_body>;
using BeastParser = boost::beast::http::request_parser<boost::beast::http::string_body>;

void ConfigureParser(const HttpLimits& limits, BeastParser* parser);

// Once the parser's header is done: the refusal to send (then close), or nullopt to go on.
std::optional<RestResponse> CheckHeader(const BeastParser& parser, const HttpLimits& limits);

// The refusal for a read that failed with `ec` (431, 413 or 400).
RestResponse ResponseForReadError(const boost::beast::error_code& ec, const HttpLimits& limits);

// Whether the client waits for "100 Continue" before sending its body.
bool WantsContinue(const BeastParser& parser);

// The Authorization header's value ("" when absent).
std::string AuthorizationKey(const BeastRequest& request);

// The request as the Router sees it (HEAD as GET, lower-cased header names, decoded query);
// moves the body out of `request`. InvalidArgument for an undecodable query string.
absl::StatusOr<RestRequest> ToRestRequest(BeastRequest& request, const std::string& peer);

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_BEAST_H_
