// REST/JSON transcoding for protobuf services, driven by google.api.http annotations.
//
// Contract:
// - AddMethod reads the method's google.api.http rule (get/put/post/delete/patch/custom, body,
//   response_body, additional_bindings) and registers one route per binding. It returns
//   InvalidArgument, registering nothing, for a method without the option, a template that does
//   not parse, or field paths/body fields that do not resolve in the request type.
// - Handle never throws and never crashes on any input: it matches method + path (404 when no
//   template matches the path, 405 with an Allow header when templates match but not for this
//   HTTP method), builds a fresh request message (generated or DynamicMessage), fills it from the
//   body (strict protobuf JSON: unknown fields, wrong types and malformed JSON are 400), the path
//   variables and the query parameters (field_binding.h; its errors are 400), calls the handler and
//   prints its response with the proto JSON mapping (proto field names, primitive fields always
//   printed). A blank body means an empty message for body "*" and leaves the field unset for body
//   "<field>"; a rule without a body rejects a non-blank one. The body field must be a singular
//   message field. Every error is an AIP-193 body rendered from hitchhike.v1.ErrorBody
//   (error_response.h).
// - Registration is not synchronized: add every method before the first Handle. After that,
//   Handle is const and safe to call from many threads at once (handlers must be thread-safe).
// - Paths are split, decoded and matched by the rules of path_template.h; a path that does not
//   split (no leading '/', an invalid percent escape) is 400. Of several templates matching one
//   path, the one with fewer "**" and then more literal segments wins; ties go to registration
//   order.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_ROUTER_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_ROUTER_H_

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/dynamic_message.h"
#include "google/protobuf/message.h"
#include "server/transport/rest/error_response.h"
#include "server/transport/rest/field_binding.h"
#include "server/transport/rest/http_message.h"
#include "server/transport/rest/path_template.h"

namespace hh::rest {

// `request` is the filled input message, `response` a fresh output message to fill. A non-OK
// status becomes an AIP-193 error (errors.h: ErrorInfo/RetryInfo payloads are honoured).
using Handler =
    std::function<absl::Status(const RestRequest& http, const google::protobuf::Message& request,
                               google::protobuf::Message* response)>;

struct RouterOptions {
  // Query parameters consumed elsewhere (e.g. by authentication) and never mapped to fields.
  std::vector<std::string> ignored_query_parameters;
};

class Router {
 public:
  Router();
  explicit Router(RouterOptions options);
  ~Router();
  Router(const Router&) = delete;
  Router& operator=(const Router&) = delete;

  absl::Status AddMethod(const google::protobuf::MethodDescriptor* method, Handler handler);

  // AddMethod for every method of `service` that has a google.api.http option and for which
  // make_handler returns a non-empty Handler; methods without the option are skipped. Stops at
  // the first error.
  absl::Status AddServiceMethods(
      const google::protobuf::ServiceDescriptor* service,
      const std::function<Handler(const google::protobuf::MethodDescriptor*)>& make_handler);

  // See the contract above. When `route` is given it receives "<HTTP method> <template>" of the
  // matched binding, or "unmatched" (404, 405, unparsable path).
  RestResponse Handle(const RestRequest& request, std::string* route = nullptr) const;

  // The RPC a request with this HTTP method and path would be routed to (the route Handle would
  // take), or null when none matches. Reads no body; safe to call from many threads at once.
  const google::protobuf::MethodDescriptor* MethodFor(const std::string& http_method,
                                                      const std::string& path) const;

  struct RouteInfo {
    std::string http_method;
    std::string path_template;
    const google::protobuf::MethodDescriptor* method;
  };
  std::vector<RouteInfo> Routes() const;

 private:
  struct Binding;
  struct Route;
  RestResponse HandleUnsafe(const RestRequest& request, std::string* route) const;
  RestResponse Dispatch(const Binding& binding,
                        const std::vector<std::pair<std::string, std::string>>& vars,
                        const RestRequest& request) const;
  RouterOptions options_;
  google::protobuf::DynamicMessageFactory dynamic_factory_;
  std::vector<std::shared_ptr<const Route>> routes_;
  std::vector<std::unique_ptr<const Binding>> bindings_;  // Most specific first.
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_ROUTER_H_
