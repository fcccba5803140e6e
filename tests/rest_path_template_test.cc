// REST path templates and query strings (server/transport/rest/path_template.h): template
// parsing of the API's shapes, rejects, matching with percent-decoding, malformed paths, and
// query-string pairs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "server/transport/rest/path_template.h"

namespace hh::rest {
namespace {

using ::testing::ElementsAre;
using ::testing::Pair;

// ---- Path templates ----

TEST(PathTemplateTest, ParsesTheApiShapes) {
  absl::StatusOr<PathTemplate> t =
      ParsePathTemplate("/v1/{mission=operators/*/missions/*}:computeHeading");
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_EQ(t->segments.size(), 5u);
  EXPECT_EQ(t->segments[0].literal, "v1");
  EXPECT_EQ(t->segments[1].literal, "operators");
  EXPECT_EQ(t->segments[2].kind, PathTemplate::Kind::kSingle);
  EXPECT_EQ(t->verb, "computeHeading");
  ASSERT_EQ(t->variables.size(), 1u);
  EXPECT_THAT(t->variables[0].field_path, ElementsAre("mission"));
  EXPECT_EQ(t->variables[0].begin, 1);
  EXPECT_EQ(t->variables[0].end, 5);
  EXPECT_TRUE(t->variables[0].multi_segment);

  t = ParsePathTemplate("/v1/{parent=operators/*}/missions");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->segments.size(), 4u);
  EXPECT_EQ(t->verb, "");

  t = ParsePathTemplate("/v1/forecasts");
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t->variables.empty());

  t = ParsePathTemplate("/v1/{a.b}");
  ASSERT_TRUE(t.ok());
  EXPECT_THAT(t->variables[0].field_path, ElementsAre("a", "b"));
  EXPECT_FALSE(t->variables[0].multi_segment);
  EXPECT_EQ(t->segments[1].kind, PathTemplate::Kind::kSingle);

  t = ParsePathTemplate("/v1/files/{path=**}:stat");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->segments[2].kind, PathTemplate::Kind::kMulti);
  EXPECT_TRUE(t->variables[0].multi_segment);
  EXPECT_EQ(t->verb, "stat");

  t = ParsePathTemplate("/v1/*/x/**");
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t->variables.empty());
}

TEST(PathTemplateTest, RejectsBadTemplates) {
  for (const char* bad : {"", "v1/x", "/", "/v1/{name", "/v1/{na-me}", "/v1/**/**", "/v1/{a={b}}",
                          "/v1//x", "/v1/x:", "/v1/{a}/{a}", "/v1/x:y/z", "/v1/{}", "/v1/{1a}",
                          "/v1/{a=}", "/v1/x*", "/v1/{a.}"}) {
    EXPECT_FALSE(ParsePathTemplate(bad).ok()) << bad;
  }
}

std::optional<std::vector<std::pair<std::string, std::string>>> Match(const std::string& tmpl,
                                                                      const std::string& path) {
  absl::StatusOr<PathTemplate> t = ParsePathTemplate(tmpl);
  EXPECT_TRUE(t.ok()) << tmpl;
  absl::StatusOr<SplitPath> p = SplitRequestPath(path);
  EXPECT_TRUE(p.ok()) << path;
  if (!t.ok() || !p.ok()) return std::nullopt;
  return MatchPathTemplate(*t, *p);
}

TEST(PathTemplateTest, MatchesAndDecodes) {
  auto m = Match("/v1/{mission=operators/*/missions/*}:computeHeading",
                 "/v1/operators/op%201/missions/m%2F2:computeHeading");
  ASSERT_TRUE(m.has_value());
  // Multi-segment variables keep %2F encoded; everything else is decoded.
  EXPECT_THAT(*m, ElementsAre(Pair("mission", "operators/op 1/missions/m%2F2")));
  // Single-segment variables decode fully.
  m = Match("/v1/{a.b}", "/v1/x%2Fy%3Az");
  ASSERT_TRUE(m.has_value());
  EXPECT_THAT(*m, ElementsAre(Pair("a.b", "x/y:z")));
  // The verb is split from the last segment only; %3A never starts a verb.
  EXPECT_FALSE(Match("/v1/{name=shelves/*}", "/v1/shelves/s:frob").has_value());
  EXPECT_TRUE(Match("/v1/{name=shelves/*}:frob", "/v1/shelves/s:frob").has_value());
  m = Match("/v1/{name=shelves/*}", "/v1/shelves/s%3Afrob");
  ASSERT_TRUE(m.has_value());
  EXPECT_THAT(*m, ElementsAre(Pair("name", "shelves/s:frob")));
  EXPECT_FALSE(Match("/v1/{name=shelves/*}:frob", "/v1/shelves/s%3Afrob").has_value());
  // A colon in an inner segment is just a character.
  m = Match("/v1/{name=shelves/*/books/*}", "/v1/shelves/a:b/books/c");
  ASSERT_TRUE(m.has_value());
  EXPECT_THAT(*m, ElementsAre(Pair("name", "shelves/a:b/books/c")));
  // ** takes zero or more segments, also before a verb.
  m = Match("/v1/files/{path=**}", "/v1/files/a/b%20c/d");
  ASSERT_TRUE(m.has_value());
  EXPECT_THAT(*m, ElementsAre(Pair("path", "a/b c/d")));
  m = Match("/v1/files/{path=**}", "/v1/files");
  ASSERT_TRUE(m.has_value());
  EXPECT_THAT(*m, ElementsAre(Pair("path", "")));
  m = Match("/v1/files/{path=**}:stat", "/v1/files/a/b:stat");
  ASSERT_TRUE(m.has_value());
  EXPECT_THAT(*m, ElementsAre(Pair("path", "a/b")));
  m = Match("/v1/**/tail/{x}", "/v1/a/b/tail/q");
  ASSERT_TRUE(m.has_value());
  EXPECT_THAT(*m, ElementsAre(Pair("x", "q")));
  // Literals compare decoded; * needs a non-empty segment; counts must agree.
  EXPECT_TRUE(Match("/v1/forecasts", "/v%31/forecasts").has_value());
  EXPECT_FALSE(Match("/v1/{name=forecasts/*}", "/v1/forecasts/").has_value());
  EXPECT_FALSE(Match("/v1/{name=forecasts/*}", "/v1/forecasts/a/b").has_value());
  EXPECT_FALSE(Match("/v1/forecasts", "/v1/forecasts/x").has_value());
  EXPECT_FALSE(Match("/v1/forecasts", "/v2/forecasts").has_value());
}

TEST(PathTemplateTest, SplitRejectsMalformedPaths) {
  EXPECT_FALSE(SplitRequestPath("").ok());
  EXPECT_FALSE(SplitRequestPath("v1/x").ok());
  EXPECT_FALSE(SplitRequestPath("/v1/%zz").ok());
  EXPECT_FALSE(SplitRequestPath("/v1/%4").ok());
  EXPECT_FALSE(SplitRequestPath("/v1/%").ok());
  absl::StatusOr<SplitPath> p = SplitRequestPath("/a/b:c:d");
  ASSERT_TRUE(p.ok());
  EXPECT_THAT(p->segments, ElementsAre("a", "b:c"));
  EXPECT_EQ(p->verb, "d");
}

TEST(QueryStringTest, DecodesPairs) {
  auto q = ParseQueryString("a=1&b=x%20y+z&c&&d=%3D");
  ASSERT_TRUE(q.ok());
  EXPECT_THAT(*q, ElementsAre(Pair("a", "1"), Pair("b", "x y z"), Pair("c", ""), Pair("d", "=")));
  EXPECT_FALSE(ParseQueryString("a=%g0").ok());
}

}  // namespace
}  // namespace hh::rest
