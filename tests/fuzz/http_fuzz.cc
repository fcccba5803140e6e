// libFuzzer target for the HTTP front end's request reading (server/transport/rest/
// http_request_reader.h: Boost.Beast's parser with our limits, header checks and conversion),
// the strict JSON check the router runs on bodies (json_strict.h), and then the router itself
// on every complete request.
//
// Input: raw bytes as a client would send them; small limits (512-byte header, 1 KiB body) so the
// fuzzer reaches the limit paths. Invariants: nothing crashes; a rejection is 400, 413 or 431
// with an AIP-193 body that parses back into hitchhike.v1.ErrorBody with code == status; a
// complete request consumed no more than the input; a complete request's body is within the
// limit; every router response to it has a valid status and, if an error, an AIP-193 body.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "absl/strings/string_view.h"
#include "google/protobuf/util/json_util.h"
#include "hhtest/rest_test.pb.h"
#include "hitchhike/v1/common.pb.h"
#include "server/transport/rest/http_request_reader.h"
#include "server/transport/rest/json_strict.h"
#include "server/transport/rest/router.h"

namespace {

namespace pb = google::protobuf;

const hh::rest::Router& TestRouter() {
  static const hh::rest::Router* const router = [] {
    auto* r = new hh::rest::Router();
    const pb::ServiceDescriptor* service =
        hhtest::Book::descriptor()->file()->FindServiceByName("Library");
    absl::Status st = r->AddServiceMethods(service, [](const pb::MethodDescriptor*) {
      return hh::rest::Handler([](const hh::rest::RestRequest&, const pb::Message&, pb::Message*) {
        return absl::OkStatus();
      });
    });
    if (!st.ok()) std::abort();
    return r;
  }();
  return *router;
}

void CheckErrorBody(const hh::rest::RestResponse& r) {
  hitchhike::v1::ErrorBody body;
  if (!pb::util::JsonStringToMessage(r.body, &body).ok() || body.error().code() != r.status) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view input(reinterpret_cast<const char*>(data), size);
  (void)hh::rest::CheckStrictJson(input);
  hh::rest::HttpLimits limits;
  limits.max_header_bytes = 512;
  limits.max_body_bytes = 1024;
  hh::rest::ParsedHttpRequest p = hh::rest::ParseHttpRequest(input, limits);
  if (p.consumed > size) std::abort();
  switch (p.outcome) {
    case hh::rest::ParsedHttpRequest::Outcome::kRejected:
      if (p.rejection.status != 400 && p.rejection.status != 413 && p.rejection.status != 431) {
        std::abort();
      }
      CheckErrorBody(p.rejection);
      break;
    case hh::rest::ParsedHttpRequest::Outcome::kComplete: {
      if (p.request.body.size() > limits.max_body_bytes) std::abort();
      hh::rest::RestResponse r = TestRouter().Handle(p.request, nullptr);
      if (r.status < 200 || r.status > 599) std::abort();
      if (r.status != 200) CheckErrorBody(r);
      break;
    }
    case hh::rest::ParsedHttpRequest::Outcome::kIncomplete:
      break;
  }
  return 0;
}
