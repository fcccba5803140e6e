// REST router (server/transport/rest/router.h) over a test service: registration from the
// google.api.http annotations, the body, path and query fill rules, strict JSON, 404 and 405,
// handler errors with their details, ignored query parameters, and dynamic messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "google/api/annotations.pb.h"
#include "google/protobuf/descriptor.pb.h"
#include "google/protobuf/dynamic_message.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/time_util.h"
#include "google/rpc/error_details.pb.h"
#include "hhtest/rest_test.pb.h"
#include "hitchhike/v1/common.pb.h"
#include "server/serving/errors.h"
#include "server/transport/rest/router.h"
#include "tests/rest_test_util.h"

namespace hh::rest {
namespace {

namespace pb = google::protobuf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const pb::ServiceDescriptor* LibraryService() {
  return hhtest::Book::descriptor()->file()->FindServiceByName("Library");
}

using test::ErrorInfoOf;
using test::Header;
using test::ParseErrorBody;
// ---- Router over the test service ----

class RouterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::Status st = router_.AddServiceMethods(
        LibraryService(), [this](const pb::MethodDescriptor* m) -> Handler {
          return [this, m](const RestRequest&, const pb::Message& req,
                           pb::Message* resp) -> absl::Status {
            last_method_ = m->name();
            last_.reset(req.New());
            last_->CopyFrom(req);
            if (respond_) return respond_(req, resp);
            return absl::OkStatus();
          };
        });
    ASSERT_TRUE(st.ok()) << st;
  }

  RestResponse Call(const std::string& method, const std::string& path,
                    const std::string& body = "",
                    std::vector<std::pair<std::string, std::string>> query = {}) {
    last_.reset();
    last_method_.clear();
    RestRequest r;
    r.method = method;
    r.path = path;
    r.body = body;
    r.query = std::move(query);
    route_.clear();
    return router_.Handle(r, &route_);
  }

  template <typename T>
  T Last() {
    T out;
    EXPECT_NE(last_, nullptr) << "handler not called";
    if (last_ != nullptr) out.CopyFrom(*last_);
    return out;
  }

  void ExpectBadRequest(const RestResponse& r, const std::string& reason,
                        const std::string& message_part) {
    EXPECT_EQ(r.status, 400) << r.body;
    hitchhike::v1::ErrorBody body = ParseErrorBody(r);
    EXPECT_EQ(body.error().code(), 400);
    EXPECT_EQ(body.error().status(), "INVALID_ARGUMENT");
    EXPECT_THAT(body.error().message(), HasSubstr(message_part));
    google::rpc::ErrorInfo info = ErrorInfoOf(body);
    EXPECT_EQ(info.reason(), reason);
    EXPECT_EQ(info.domain(), "hitchhike.dev");
    EXPECT_EQ(last_, nullptr) << "the handler must not run on a bad request";
  }

  Router router_;
  std::unique_ptr<pb::Message> last_;
  std::string last_method_;
  std::string route_;
  std::function<absl::Status(const pb::Message&, pb::Message*)> respond_;
};

TEST_F(RouterTest, MethodWithoutAnnotationIsRejected) {
  Router r;
  absl::Status st = r.AddMethod(
      LibraryService()->FindMethodByName("Plain"),
      [](const RestRequest&, const pb::Message&, pb::Message*) { return absl::OkStatus(); });
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(st.message()), HasSubstr("google.api.http"));
  EXPECT_TRUE(r.Routes().empty());
}

TEST_F(RouterTest, RegistersEveryBinding) {
  std::vector<std::string> routes;
  for (const Router::RouteInfo& r : router_.Routes()) {
    routes.push_back(r.http_method + " " + r.path_template);
  }
  EXPECT_THAT(
      routes,
      ::testing::UnorderedElementsAre(
          "GET /v1/{parent=shelves/*}/books", "GET /v1/{name=shelves/*/books/*}",
          "GET /v1/archive/{name=shelves/*/books/*}", "POST /v1/{parent=shelves/*}/books",
          "PATCH /v1/{book.name=shelves/*/books/*}", "DELETE /v1/{name=shelves/*/books/*}",
          "POST /v1/shelves", "POST /v1/{name=shelves/*/books/*}:frob", "GET /v1/files/{path=**}",
          "GET /v1/files/{path=**}:stat", "PURGE /v1/{name=shelves/*}:purge"));
}

TEST_F(RouterTest, ListFillsPathAndEveryQueryKind) {
  respond_ = [](const pb::Message&, pb::Message* resp) {
    auto* out = static_cast<hhtest::ListBooksResponse*>(resp);
    out->add_books()->set_name("shelves/s1/books/b1");
    out->set_next_page_token("n");
    return absl::OkStatus();
  };
  std::string cursor = "\x01\x02\xff";
  RestResponse r = Call("GET", "/v1/shelves/s1/books", "",
                        {{"page_size", "10"},
                         {"pageToken", "abc"},
                         {"genre", "GENRE_SCIENCE"},
                         {"tags", "a"},
                         {"tags", "b c"},
                         {"published_after", "2024-01-02T03:04:05.5Z"},
                         {"max_age", "3.5s"},
                         {"filter.min_pages", "100"},
                         {"filter.onlyRead", "true"},
                         {"filter.ids", "1"},
                         {"filter.ids", "-2"},
                         {"filter.author.display_name", "Ann"},
                         {"genres", "1"},
                         {"genres", "GENRE_SCIENCE"},
                         {"seed", "18446744073709551615"},
                         {"min_rating", "2.5"},
                         {"cursor", "AQL_"},
                         {"min_year", "1900"},
                         {"shuffle", "false"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(route_, "GET /v1/{parent=shelves/*}/books");
  EXPECT_EQ(last_method_, "ListBooks");
  auto req = Last<hhtest::ListBooksRequest>();
  EXPECT_EQ(req.parent(), "shelves/s1");
  EXPECT_EQ(req.page_size(), 10);
  EXPECT_EQ(req.page_token(), "abc");
  EXPECT_EQ(req.genre(), hhtest::GENRE_SCIENCE);
  EXPECT_THAT(req.tags(), ElementsAre("a", "b c"));
  EXPECT_EQ(pb::util::TimeUtil::ToString(req.published_after()), "2024-01-02T03:04:05.500Z");
  EXPECT_EQ(req.max_age().seconds(), 3);
  EXPECT_EQ(req.max_age().nanos(), 500000000);
  EXPECT_EQ(req.filter().min_pages(), 100);
  EXPECT_TRUE(req.filter().only_read());
  EXPECT_THAT(req.filter().ids(), ElementsAre(1, -2));
  EXPECT_EQ(req.filter().author().display_name(), "Ann");
  EXPECT_THAT(req.genres(), ElementsAre(hhtest::GENRE_FICTION, hhtest::GENRE_SCIENCE));
  EXPECT_EQ(req.seed(), 18446744073709551615ull);
  EXPECT_FLOAT_EQ(req.min_rating(), 2.5f);
  EXPECT_EQ(req.cursor(), cursor);
  ASSERT_TRUE(req.has_min_year());
  EXPECT_EQ(req.min_year().value(), 1900);
  EXPECT_EQ(req.order_case(), hhtest::ListBooksRequest::kShuffle);
  // Output: proto field names, and primitive fields printed even when zero.
  EXPECT_EQ(r.content_type, "application/json");
  EXPECT_THAT(r.body, HasSubstr("\"next_page_token\":\"n\""));
  EXPECT_THAT(r.body, HasSubstr("\"total_size\":0"));
  EXPECT_THAT(r.body, HasSubstr("\"page_count\":0"));
  EXPECT_THAT(r.body, HasSubstr("\"read\":false"));
}

TEST_F(RouterTest, QueryErrorsAre400) {
  struct Case {
    std::vector<std::pair<std::string, std::string>> query;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{{"nope", "1"}}, "no such field"},
      {{{"page_size", "abc"}}, "int32"},
      {{{"page_size", "99999999999"}}, "int32"},
      {{{"seed", "-1"}}, "uint64"},
      {{{"genre", "GENRE_NOPE"}}, "enum hhtest.Genre"},
      {{{"genre", "7"}}, "enum"},
      {{{"filter.only_read", "yes"}}, "bool"},
      {{{"page_size", "1"}, {"page_size", "2"}}, "more than once"},
      {{{"order_by", "title"}, {"shuffle", "true"}}, "same oneof"},
      {{{"filter", "x"}}, "dotted names"},
      {{{"parent", "shelves/x"}}, "bound by the path"},
      {{{"published_after", "yesterday"}}, "RFC 3339"},
      {{{"max_age", "3 hours"}}, "duration"},
      {{{"tags", "\xff"}}, "UTF-8"},
      {{{"cursor", "!!"}}, "base64"},
      {{{"filter.ids.x", "1"}}, "not a singular message"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.query[0].first + "=" + c.query[0].second);
    ExpectBadRequest(Call("GET", "/v1/shelves/s1/books", "", c.query), "INVALID_QUERY_PARAMETER",
                     c.message);
  }
}

TEST_F(RouterTest, GetByNameAndAdditionalBinding) {
  RestResponse r = Call("GET", "/v1/shelves/s1/books/b%20one", "", {{"include_notes", "true"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(last_method_, "GetBook");
  EXPECT_EQ(Last<hhtest::GetBookRequest>().name(), "shelves/s1/books/b one");
  EXPECT_TRUE(Last<hhtest::GetBookRequest>().include_notes());
  r = Call("GET", "/v1/archive/shelves/s1/books/b1");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(last_method_, "GetBook");
  EXPECT_EQ(route_, "GET /v1/archive/{name=shelves/*/books/*}");
  EXPECT_EQ(Last<hhtest::GetBookRequest>().name(), "shelves/s1/books/b1");
}

TEST_F(RouterTest, BodyFieldFillsThatField) {
  respond_ = [](const pb::Message& req, pb::Message* resp) {
    const auto& in = static_cast<const hhtest::CreateBookRequest&>(req);
    *static_cast<hhtest::Book*>(resp) = in.book();
    return absl::OkStatus();
  };
  RestResponse r = Call("POST", "/v1/shelves/s1/books",
                        R"({"title":"T","pageCount":3,"genre":"GENRE_FICTION",
                            "publish_time":"2024-01-01T00:00:00Z","tags":["x","y"],
                            "author":{"display_name":"Ann","bornYear":1970}})",
                        {{"book_id", "b7"}});
  ASSERT_EQ(r.status, 200) << r.body;
  auto req = Last<hhtest::CreateBookRequest>();
  EXPECT_EQ(req.parent(), "shelves/s1");
  EXPECT_EQ(req.book_id(), "b7");
  EXPECT_EQ(req.book().title(), "T");
  EXPECT_EQ(req.book().page_count(), 3);
  EXPECT_EQ(req.book().genre(), hhtest::GENRE_FICTION);
  EXPECT_EQ(req.book().publish_time().seconds(), 1704067200);
  EXPECT_THAT(req.book().tags(), ElementsAre("x", "y"));
  EXPECT_EQ(req.book().author().born_year(), 1970);
  EXPECT_THAT(r.body, HasSubstr("\"publish_time\":\"2024-01-01T00:00:00Z\""));
  EXPECT_THAT(r.body, HasSubstr("\"genre\":\"GENRE_FICTION\""));
  EXPECT_THAT(r.body, HasSubstr("\"rating\":0"));
  // The body owns "book": the query may not reach into it.
  ExpectBadRequest(Call("POST", "/v1/shelves/s1/books", "{}", {{"book.title", "x"}}),
                   "INVALID_QUERY_PARAMETER", "bound by the body");
}

TEST_F(RouterTest, NestedPathFieldWinsOverTheBody) {
  RestResponse r =
      Call("PATCH", "/v1/shelves/s1/books/b2", R"({"title":"New","name":"shelves/x/books/y"})",
           {{"allow_missing", "true"}});
  ASSERT_EQ(r.status, 200) << r.body;
  auto req = Last<hhtest::UpdateBookRequest>();
  EXPECT_EQ(req.book().name(), "shelves/s1/books/b2");
  EXPECT_EQ(req.book().title(), "New");
  EXPECT_TRUE(req.allow_missing());
}

TEST_F(RouterTest, BodyStarFillsTheWholeMessage) {
  RestResponse r = Call("POST", "/v1/shelves",
                        R"({"shelf":{"name":"shelves/s9","theme":"sea","capacity":4,"public":true},
                            "requestId":"r1"})");
  ASSERT_EQ(r.status, 200) << r.body;
  auto req = Last<hhtest::CreateShelfRequest>();
  EXPECT_EQ(req.shelf().theme(), "sea");
  EXPECT_EQ(req.shelf().capacity(), 4);
  EXPECT_TRUE(req.shelf().public_());
  EXPECT_EQ(req.request_id(), "r1");
  // Empty output: primitive fields still printed, exactly in field order.
  EXPECT_EQ(r.body, R"({"name":"","theme":"","capacity":0,"public":false})");
  // An empty body is an empty message.
  ASSERT_EQ(Call("POST", "/v1/shelves", " \n").status, 200);
  // With body "*" there are no query parameters.
  ExpectBadRequest(Call("POST", "/v1/shelves", "{}", {{"request_id", "r"}}),
                   "INVALID_QUERY_PARAMETER", "request body carries every field");
}

TEST_F(RouterTest, CustomVerbWithBodyStar) {
  respond_ = [](const pb::Message& req, pb::Message* resp) {
    const auto& in = static_cast<const hhtest::FrobBookRequest&>(req);
    auto* out = static_cast<hhtest::FrobBookResponse*>(resp);
    out->set_name(in.name());
    out->set_strength(in.strength());
    return absl::OkStatus();
  };
  RestResponse r =
      Call("POST", "/v1/shelves/s1/books/b1:frob", R"({"strength":3,"notes":["a","b"]})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(route_, "POST /v1/{name=shelves/*/books/*}:frob");
  auto req = Last<hhtest::FrobBookRequest>();
  EXPECT_EQ(req.name(), "shelves/s1/books/b1");
  EXPECT_THAT(req.notes(), ElementsAre("a", "b"));
  // always_print_primitive_fields: false and 0 appear (int64 as a JSON string).
  EXPECT_EQ(r.body, R"({"name":"shelves/s1/books/b1","strength":3,"frobbed":false,"count":"0"})");
}

TEST_F(RouterTest, DoubleStarAndVerbRoutes) {
  ASSERT_EQ(Call("GET", "/v1/files/a/b/c.txt").status, 200);
  EXPECT_EQ(last_method_, "GetFile");
  EXPECT_EQ(Last<hhtest::GetFileRequest>().path(), "a/b/c.txt");
  ASSERT_EQ(Call("GET", "/v1/files/a/b:stat").status, 200);
  EXPECT_EQ(last_method_, "StatFile");
  EXPECT_EQ(Last<hhtest::GetFileRequest>().path(), "a/b");
  ASSERT_EQ(Call("GET", "/v1/files/a/b%3Astat").status, 200);
  EXPECT_EQ(last_method_, "GetFile");
  EXPECT_EQ(Last<hhtest::GetFileRequest>().path(), "a/b:stat");
  ASSERT_EQ(Call("PURGE", "/v1/shelves/s3:purge").status, 200);
  EXPECT_EQ(last_method_, "PurgeShelf");
  EXPECT_EQ(Last<hhtest::Shelf>().name(), "shelves/s3");
}

TEST_F(RouterTest, StrictJsonErrors) {
  const std::string path = "/v1/shelves/s1/books/b1:frob";
  for (const char* bad : {"{", "{\"strength\":\"x\"}", "{\"nope\":1}", "[1]", "{}x",
                          "{\"strength\":1.5}", "\"\xff\"", "{\"strength\":true}"}) {
    SCOPED_TRACE(bad);
    ExpectBadRequest(Call("POST", path, bad), "INVALID_BODY", "invalid JSON body");
  }
  // The exact shape: {"error":{"code","message","status","details":[{"@type",...}]}}.
  RestResponse r = Call("POST", path, "{\"nope\":1}");
  EXPECT_THAT(r.body, StartsWith("{\"error\":{\"code\":400,\"message\":\"invalid JSON body: "));
  EXPECT_THAT(r.body, HasSubstr("\"status\":\"INVALID_ARGUMENT\",\"details\":[{\"@type\":"
                                "\"type.googleapis.com/google.rpc.ErrorInfo\",\"reason\":"
                                "\"INVALID_BODY\",\"domain\":\"hitchhike.dev\""));
  EXPECT_THAT(r.body, HasSubstr("nope"));  // The parser names the field.
  // A GET binding takes no body.
  ExpectBadRequest(Call("GET", "/v1/shelves/s1/books/b1", "{}"), "INVALID_BODY", "no request body");
  // Path values must be valid UTF-8.
  ExpectBadRequest(Call("GET", "/v1/shelves/s1/books/%FF"), "INVALID_PATH_PARAMETER", "UTF-8");
}

TEST_F(RouterTest, NotFoundAndMethodNotAllowed) {
  RestResponse r = Call("GET", "/v1/nothing/here");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(route_, "unmatched");
  hitchhike::v1::ErrorBody body = ParseErrorBody(r);
  EXPECT_EQ(body.error().code(), 404);
  EXPECT_EQ(body.error().status(), "NOT_FOUND");
  EXPECT_EQ(ErrorInfoOf(body).reason(), "ROUTE_NOT_FOUND");

  r = Call("DELETE", "/v1/shelves/s1/books");
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(route_, "unmatched");
  EXPECT_EQ(Header(r, "Allow"), "GET, POST");
  body = ParseErrorBody(r);
  EXPECT_EQ(body.error().code(), 405);
  google::rpc::ErrorInfo info = ErrorInfoOf(body);
  EXPECT_EQ(info.reason(), "METHOD_NOT_ALLOWED");
  EXPECT_EQ(info.metadata().at("allow"), "GET, POST");

  for (const char* path : {"", "no-slash", "/%", "/v1/%zz/books"}) {
    r = Call("GET", path);
    EXPECT_EQ(r.status, 400) << path;
    EXPECT_EQ(ErrorInfoOf(ParseErrorBody(r)).reason(), "INVALID_PATH");
  }
  EXPECT_EQ(last_, nullptr);
}

TEST_F(RouterTest, HandlerErrorsCarryDetails) {
  respond_ = [](const pb::Message&, pb::Message*) {
    return WithErrorInfo(absl::NotFoundError("book shelves/s1/books/b1 not found"),
                         "BOOK_NOT_FOUND", {{"name", "shelves/s1/books/b1"}});
  };
  RestResponse r = Call("GET", "/v1/shelves/s1/books/b1");
  EXPECT_EQ(r.status, 404);
  hitchhike::v1::ErrorBody body = ParseErrorBody(r);
  EXPECT_EQ(body.error().message(), "book shelves/s1/books/b1 not found");
  EXPECT_EQ(body.error().status(), "NOT_FOUND");
  google::rpc::ErrorInfo info = ErrorInfoOf(body);
  EXPECT_EQ(info.reason(), "BOOK_NOT_FOUND");
  EXPECT_EQ(info.domain(), "hitchhike.dev");
  EXPECT_EQ(info.metadata().at("name"), "shelves/s1/books/b1");
  EXPECT_EQ(Header(r, "Retry-After"), "<none>");

  respond_ = [](const pb::Message&, pb::Message*) {
    return WithRetryAfter(WithErrorInfo(absl::ResourceExhaustedError("slow down"), "RATE_LIMITED"),
                          2.2);
  };
  r = Call("GET", "/v1/shelves/s1/books/b1");
  EXPECT_EQ(r.status, 429);
  EXPECT_EQ(Header(r, "Retry-After"), "3");
  body = ParseErrorBody(r);
  EXPECT_EQ(body.error().status(), "RESOURCE_EXHAUSTED");
  EXPECT_EQ(ErrorInfoOf(body).reason(), "RATE_LIMITED");
  ASSERT_EQ(body.error().details_size(), 2);
  google::rpc::RetryInfo retry;
  ASSERT_TRUE(body.error().details(1).UnpackTo(&retry));
  EXPECT_EQ(retry.retry_delay().seconds(), 2);
  EXPECT_NEAR(retry.retry_delay().nanos(), 200000000, 1);
  EXPECT_THAT(r.body, HasSubstr("\"retry_delay\":\"2.200s\""));

  // Without ErrorInfo the body still has one, with the code name as reason.
  respond_ = [](const pb::Message&, pb::Message*) { return absl::UnavailableError("later"); };
  r = Call("GET", "/v1/shelves/s1/books/b1");
  EXPECT_EQ(r.status, 503);
  info = ErrorInfoOf(ParseErrorBody(r));
  EXPECT_EQ(info.reason(), "UNAVAILABLE");
  EXPECT_EQ(info.domain(), "hitchhike.dev");

  // Exceptions become 500, never escape.
  respond_ = [](const pb::Message&, pb::Message*) -> absl::Status {
    throw std::runtime_error("boom");
  };
  r = Call("GET", "/v1/shelves/s1/books/b1");
  EXPECT_EQ(r.status, 500);
  EXPECT_EQ(ParseErrorBody(r).error().status(), "INTERNAL");

  // Invalid UTF-8 in a handler's message is sanitized, the body stays valid JSON.
  respond_ = [](const pb::Message&, pb::Message*) {
    return absl::InvalidArgumentError("bad \xff byte");
  };
  r = Call("GET", "/v1/shelves/s1/books/b1");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(ParseErrorBody(r).error().message(), "bad \xEF\xBF\xBD byte");
}

TEST(RouterOptionsTest, IgnoredQueryParametersAreSkipped) {
  Router router(RouterOptions{{"key"}});
  ASSERT_TRUE(router
                  .AddMethod(LibraryService()->FindMethodByName("GetBook"),
                             [](const RestRequest&, const pb::Message&, pb::Message*) {
                               return absl::OkStatus();
                             })
                  .ok());
  RestRequest r;
  r.method = "GET";
  r.path = "/v1/shelves/s/books/b";
  r.query = {{"key", "secret"}};
  EXPECT_EQ(router.Handle(r).status, 200);
  r.query = {{"other", "x"}};
  EXPECT_EQ(router.Handle(r).status, 400);
}

// A method from a runtime-built descriptor pool: requests are DynamicMessages.
TEST(DynamicRouterTest, AcceptsDynamicMessages) {
  pb::FileDescriptorProto file;
  file.set_name("dyn/dyn.proto");
  file.set_package("dyn");
  file.set_syntax("proto3");
  file.add_dependency("google/api/annotations.proto");
  pb::DescriptorProto* thing = file.add_message_type();
  thing->set_name("Thing");
  pb::FieldDescriptorProto* id = thing->add_field();
  id->set_name("id");
  id->set_number(1);
  id->set_type(pb::FieldDescriptorProto::TYPE_STRING);
  id->set_label(pb::FieldDescriptorProto::LABEL_OPTIONAL);
  pb::FieldDescriptorProto* n = thing->add_field();
  n->set_name("n");
  n->set_number(2);
  n->set_type(pb::FieldDescriptorProto::TYPE_INT32);
  n->set_label(pb::FieldDescriptorProto::LABEL_OPTIONAL);
  pb::ServiceDescriptorProto* svc = file.add_service();
  svc->set_name("Things");
  pb::MethodDescriptorProto* get = svc->add_method();
  get->set_name("GetThing");
  get->set_input_type(".dyn.Thing");
  get->set_output_type(".dyn.Thing");
  get->mutable_options()->MutableExtension(google::api::http)->set_get("/v1/things/{id}");
  pb::MethodDescriptorProto* bad = svc->add_method();
  bad->set_name("Bad");
  bad->set_input_type(".dyn.Thing");
  bad->set_output_type(".dyn.Thing");
  bad->mutable_options()->MutableExtension(google::api::http)->set_get("/v1/{id");
  pb::MethodDescriptorProto* wrong = svc->add_method();
  wrong->set_name("WrongField");
  wrong->set_input_type(".dyn.Thing");
  wrong->set_output_type(".dyn.Thing");
  wrong->mutable_options()->MutableExtension(google::api::http)->set_get("/v1/{missing}");

  pb::DescriptorPool pool(pb::DescriptorPool::generated_pool());
  const pb::FileDescriptor* fd = pool.BuildFile(file);
  ASSERT_NE(fd, nullptr);
  const pb::ServiceDescriptor* service = fd->FindServiceByName("Things");
  Handler echo = [](const RestRequest&, const pb::Message& req, pb::Message* resp) {
    resp->CopyFrom(req);
    const pb::FieldDescriptor* nf = resp->GetDescriptor()->FindFieldByName("n");
    resp->GetReflection()->SetInt32(resp, nf, resp->GetReflection()->GetInt32(*resp, nf) + 1);
    return absl::OkStatus();
  };
  Router router;
  EXPECT_EQ(router.AddMethod(service->FindMethodByName("Bad"), echo).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(router.AddMethod(service->FindMethodByName("WrongField"), echo).code(),
            absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE(router.AddMethod(service->FindMethodByName("GetThing"), echo).ok());
  RestRequest r;
  r.method = "GET";
  r.path = "/v1/things/t%2F1";
  r.query = {{"n", "41"}};
  RestResponse resp = router.Handle(r);
  EXPECT_EQ(resp.status, 200) << resp.body;
  EXPECT_EQ(resp.body, R"({"id":"t/1","n":42})");
}

}  // namespace
}  // namespace hh::rest
