#include "server/transport/rest/router.h"

#include <algorithm>
#include <exception>
#include <optional>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "google/api/annotations.pb.h"
#include "google/api/http.pb.h"
#include "server/planning/common/proto_json.h"
#include "server/serving/errors.h"

namespace hh::rest {
namespace {

namespace pb = google::protobuf;

std::string MethodRouteName(absl::string_view http_method, absl::string_view tmpl) {
  return absl::StrCat(http_method, " ", tmpl);
}

}  // namespace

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

const pb::MethodDescriptor* Router::MethodFor(const std::string& http_method,
                                              const std::string& path) const {
  absl::StatusOr<SplitPath> split = SplitRequestPath(path);
  if (!split.ok()) return nullptr;
  for (const auto& b : bindings_) {
    if (b->http_method != http_method) continue;
    if (MatchPathTemplate(b->tmpl, *split).has_value()) return b->route->method;
  }
  return nullptr;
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
    if (absl::Status st = SetPathVariable(in.get(), b.variable_fields[i], vars[i].second);
        !st.ok()) {
      return ErrorResponse(st);
    }
  }

  // 3. Query parameters.
  const QueryBinding query_binding = {.ignored = options_.ignored_query_parameters,
                                      .body_is_message = b.body == "*",
                                      .body_field = b.body_field,
                                      .path_fields = b.variable_names};
  if (absl::Status st = SetQueryParameters(in.get(), request.query, query_binding); !st.ok()) {
    return ErrorResponse(st);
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
