// The HTTP request and response the REST transport passes around: what http_server.h reads off
// the wire and writes back, and what the router (router.h) and its error bodies
// (error_response.h) take and give. Plain values, no behaviour.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_MESSAGE_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_MESSAGE_H_

#include <string>
#include <utility>
#include <vector>

namespace hh::rest {

struct RestRequest {
  std::string method;  // "GET", "POST", ...
  std::string path;    // Raw (still percent-encoded) path, without the query string.
  std::vector<std::pair<std::string, std::string>> query;  // Decoded name/value pairs.
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // Names lower-cased.
  std::string peer;                                          // "addr:port" of the client.
};

struct RestResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_HTTP_MESSAGE_H_
