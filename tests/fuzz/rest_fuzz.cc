// libFuzzer target for the REST transcoder (server/transport/rest/router.h).
//
// Input layout: byte 0 picks the HTTP method; the rest is "<path>\n<query string>\n<body>" (a
// path not starting with '/' gets "/v1/" in front, so the fuzzer reaches the real routes). The
// whole input is also fed to ParsePathTemplate. Invariants: Handle never crashes; every response
// status is a valid HTTP code; every non-200 response body is an AIP-193 body that parses back
// strictly into hitchhike.v1.ErrorBody with code == status; 200 bodies are JSON objects.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "absl/strings/string_view.h"
#include "google/protobuf/util/json_util.h"
#include "hhtest/rest_test.pb.h"
#include "hitchhike/v1/common.pb.h"
#include "server/transport/rest/router.h"

namespace {

namespace pb = google::protobuf;

const hh::rest::Router& TestRouter() {
  static const hh::rest::Router* const router = [] {
    auto* r = new hh::rest::Router();
    const pb::ServiceDescriptor* service =
        hhtest::Book::descriptor()->file()->FindServiceByName("Library");
    absl::Status st = r->AddServiceMethods(service, [](const pb::MethodDescriptor*) {
      return hh::rest::Handler(
          [](const hh::rest::RestRequest&, const pb::Message& req, pb::Message* resp) {
            // Echo when the types agree (PurgeShelf), so fuzzed values reach the printer.
            if (req.GetDescriptor() == resp->GetDescriptor()) resp->CopyFrom(req);
            return absl::OkStatus();
          });
    });
    if (!st.ok()) std::abort();
    return r;
  }();
  return *router;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view input(reinterpret_cast<const char*>(data), size);
  (void)hh::rest::ParsePathTemplate(input);

  static const char* const kMethods[] = {"GET", "POST", "PATCH", "DELETE", "PUT", "PURGE"};
  hh::rest::RestRequest request;
  request.method = size == 0 ? "GET" : kMethods[data[0] % 6];
  absl::string_view rest = size == 0 ? input : input.substr(1);
  size_t nl = rest.find('\n');
  absl::string_view path = rest.substr(0, nl);
  absl::string_view query;
  if (nl != absl::string_view::npos) {
    rest = rest.substr(nl + 1);
    nl = rest.find('\n');
    query = rest.substr(0, nl);
    request.body = nl == absl::string_view::npos ? "" : std::string(rest.substr(nl + 1));
  }
  request.path = !path.empty() && path[0] == '/' ? std::string(path) : "/v1/" + std::string(path);
  auto parsed = hh::rest::ParseQueryString(query);
  if (parsed.ok()) {
    request.query = *std::move(parsed);
  } else {
    request.query = {{std::string(query), std::string(query)}};
  }

  std::string route;
  hh::rest::RestResponse response = TestRouter().Handle(request, &route);
  if (response.status < 200 || response.status > 599) std::abort();
  if (response.status == 200) {
    if (response.body.empty() || response.body[0] != '{') std::abort();
  } else {
    hitchhike::v1::ErrorBody body;
    if (!pb::util::JsonStringToMessage(response.body, &body).ok()) std::abort();
    if (body.error().code() != response.status) std::abort();
  }
  return 0;
}
