// The error convention end to end (server/serving/errors.h and the REST ErrorResponse of
// server/transport/rest/error_response.h): the code -> HTTP table, AIP-193 error bodies with
// ErrorInfo, and the ErrorInfo / RetryInfo payloads with Retry-After.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "google/protobuf/util/json_util.h"
#include "google/rpc/error_details.pb.h"
#include "hitchhike/v1/common.pb.h"
#include "server/serving/errors.h"
#include "server/transport/rest/error_response.h"
#include "tests/rest_test_util.h"

namespace hh::rest {
namespace {

namespace pb = google::protobuf;

using test::ErrorInfoOf;
using test::Header;
using test::ParseErrorBody;
TEST(ErrorsTest, CodeToHttpTable) {
  const std::vector<std::tuple<absl::StatusCode, int, std::string>> table = {
      {absl::StatusCode::kOk, 200, "OK"},
      {absl::StatusCode::kCancelled, 499, "CANCELLED"},
      {absl::StatusCode::kUnknown, 500, "UNKNOWN"},
      {absl::StatusCode::kInvalidArgument, 400, "INVALID_ARGUMENT"},
      {absl::StatusCode::kDeadlineExceeded, 504, "DEADLINE_EXCEEDED"},
      {absl::StatusCode::kNotFound, 404, "NOT_FOUND"},
      {absl::StatusCode::kAlreadyExists, 409, "ALREADY_EXISTS"},
      {absl::StatusCode::kPermissionDenied, 403, "PERMISSION_DENIED"},
      {absl::StatusCode::kUnauthenticated, 401, "UNAUTHENTICATED"},
      {absl::StatusCode::kResourceExhausted, 429, "RESOURCE_EXHAUSTED"},
      {absl::StatusCode::kFailedPrecondition, 400, "FAILED_PRECONDITION"},
      {absl::StatusCode::kAborted, 409, "ABORTED"},
      {absl::StatusCode::kOutOfRange, 400, "OUT_OF_RANGE"},
      {absl::StatusCode::kUnimplemented, 501, "UNIMPLEMENTED"},
      {absl::StatusCode::kInternal, 500, "INTERNAL"},
      {absl::StatusCode::kUnavailable, 503, "UNAVAILABLE"},
      {absl::StatusCode::kDataLoss, 500, "DATA_LOSS"},
  };
  for (const auto& [code, http, name] : table) {
    EXPECT_EQ(HttpStatusFromCode(code), http) << name;
    EXPECT_EQ(CodeName(code), name);
    if (code == absl::StatusCode::kOk) continue;
    RestResponse r = ErrorResponse(absl::Status(code, "m"));
    EXPECT_EQ(r.status, http) << name;
    hitchhike::v1::ErrorBody body = ParseErrorBody(r);
    EXPECT_EQ(body.error().code(), http);
    EXPECT_EQ(body.error().status(), name);
    EXPECT_EQ(ErrorInfoOf(body).reason(), name);
  }
  EXPECT_EQ(HttpStatusFromCode(static_cast<absl::StatusCode>(99)), 500);
}

TEST(ErrorsTest, PayloadsRoundTrip) {
  absl::Status s = WithRetryAfter(
      WithErrorInfo(absl::ResourceExhaustedError("quota"), "QUOTA", {{"limit", "10"}}), 1.5);
  std::optional<google::rpc::ErrorInfo> info = GetErrorInfo(s);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->reason(), "QUOTA");
  EXPECT_EQ(info->domain(), "hitchhike.dev");
  EXPECT_EQ(info->metadata().at("limit"), "10");
  ASSERT_TRUE(GetRetryAfterSeconds(s).has_value());
  EXPECT_DOUBLE_EQ(*GetRetryAfterSeconds(s), 1.5);
  EXPECT_FALSE(GetErrorInfo(absl::NotFoundError("x")).has_value());
  EXPECT_FALSE(GetRetryAfterSeconds(absl::NotFoundError("x")).has_value());
  EXPECT_TRUE(WithErrorInfo(absl::OkStatus(), "X").ok());

  google::rpc::Status rpc = ToRpcStatus(s);
  EXPECT_EQ(rpc.code(), static_cast<int>(absl::StatusCode::kResourceExhausted));
  EXPECT_EQ(rpc.message(), "quota");
  ASSERT_EQ(rpc.details_size(), 2);
  google::rpc::ErrorInfo unpacked;
  ASSERT_TRUE(rpc.details(0).UnpackTo(&unpacked));
  EXPECT_EQ(unpacked.reason(), "QUOTA");
  google::rpc::RetryInfo retry;
  ASSERT_TRUE(rpc.details(1).UnpackTo(&retry));
  EXPECT_EQ(retry.retry_delay().seconds(), 1);
  EXPECT_EQ(retry.retry_delay().nanos(), 500000000);

  // UNAVAILABLE also gets Retry-After; other codes only carry the RetryInfo detail.
  EXPECT_EQ(Header(ErrorResponse(WithRetryAfter(absl::UnavailableError("x"), 0.1)), "Retry-After"),
            "1");
  EXPECT_EQ(Header(ErrorResponse(WithRetryAfter(absl::AbortedError("x"), 3)), "Retry-After"),
            "<none>");
}

TEST(ErrorsTest, HugeInputIsNeverEchoedBackWhole) {
  // A 1 MB value in the message (e.g. a mission_id) and in ErrorInfo metadata: both are cut.
  const std::string huge(1 << 20, 'm');
  absl::Status s = WithErrorInfo(absl::InvalidArgumentError("bad mission_id \"" + huge + "\""),
                                 "INVALID_MISSION_ID", {{"mission_id", huge}});
  RestResponse r = ErrorResponse(s);
  EXPECT_EQ(r.status, 400);
  EXPECT_LT(r.body.size(), 2048u);
  hitchhike::v1::ErrorBody body = ParseErrorBody(r);
  EXPECT_LE(body.error().message().size(), 1024u + 3);
  EXPECT_TRUE(absl::EndsWith(body.error().message(), "..."));
  google::rpc::ErrorInfo info = ErrorInfoOf(body);
  EXPECT_EQ(info.reason(), "INVALID_MISSION_ID");
  EXPECT_LE(info.metadata().at("mission_id").size(), 256u + 3);
  // Short values are kept whole.
  RestResponse small = ErrorResponse(absl::NotFoundError("mission m1 not found"));
  EXPECT_EQ(ParseErrorBody(small).error().message(), "mission m1 not found");
}

}  // namespace
}  // namespace hh::rest
