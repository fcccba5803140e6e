// Helpers for the REST tests: parse a RestResponse's AIP-193 error body strictly, take its
// ErrorInfo, read one response header.
#ifndef HITCHHIKE_TESTS_REST_TEST_UTIL_H_
#define HITCHHIKE_TESTS_REST_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <string>

#include "google/protobuf/util/json_util.h"
#include "google/rpc/error_details.pb.h"
#include "hitchhike/v1/common.pb.h"
#include "server/transport/rest/http_message.h"

namespace hh::rest::test {

inline hitchhike::v1::ErrorBody ParseErrorBody(const RestResponse& r) {
  hitchhike::v1::ErrorBody body;
  google::protobuf::util::JsonParseOptions strict;  // Unknown fields would fail: exact shape.
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(r.body, &body, strict).ok()) << r.body;
  return body;
}

inline google::rpc::ErrorInfo ErrorInfoOf(const hitchhike::v1::ErrorBody& body) {
  google::rpc::ErrorInfo info;
  EXPECT_GE(body.error().details_size(), 1);
  if (body.error().details_size() >= 1) {
    EXPECT_EQ(body.error().details(0).type_url(), "type.googleapis.com/google.rpc.ErrorInfo");
    EXPECT_TRUE(body.error().details(0).UnpackTo(&info));
  }
  return info;
}

inline std::string Header(const RestResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return v;
  }
  return "<none>";
}

}  // namespace hh::rest::test

#endif  // HITCHHIKE_TESTS_REST_TEST_UTIL_H_
