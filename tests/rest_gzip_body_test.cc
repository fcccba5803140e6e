// Gzip of REST answers (server/transport/rest/gzip_body.h): Accept-Encoding parsing, and a
// stream that zlib inflates back to the input, deterministically.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <string>
#include <vector>

#include "server/transport/rest/gzip_body.h"

namespace hh::rest {
namespace {

RestRequest With(const std::string& accept_encoding) {
  RestRequest r;
  r.headers = {{"accept-encoding", accept_encoding}};
  return r;
}

std::string Gunzip(const std::string& gz) {
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  std::vector<char> buf(1 << 20);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data()));
  z.avail_in = static_cast<uInt>(gz.size());
  z.next_out = reinterpret_cast<Bytef*>(buf.data());
  z.avail_out = static_cast<uInt>(buf.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END);
  const size_t n = static_cast<size_t>(z.total_out);
  inflateEnd(&z);
  return std::string(buf.data(), std::min(n, buf.size()));
}

TEST(GzipBodyTest, AcceptEncoding) {
  EXPECT_TRUE(AcceptsGzip(With("gzip, deflate, br")));
  EXPECT_TRUE(AcceptsGzip(With("br;q=1.0, GZip;q=0.8")));
  EXPECT_TRUE(AcceptsGzip(With("*")));
  EXPECT_FALSE(AcceptsGzip(With("gzip;q=0")));
  EXPECT_FALSE(AcceptsGzip(With("gzip; q=0.000, br")));
  EXPECT_FALSE(AcceptsGzip(With("br, deflate")));
  EXPECT_FALSE(AcceptsGzip(With("x-gzip2")));
  EXPECT_FALSE(AcceptsGzip(RestRequest{}));
}

TEST(GzipBodyTest, InflatesBackToTheInputAndIsDeterministic) {
  std::string json = "{\"vessels\":[";
  for (int i = 0; i < 500; ++i)
    json += "{\"name\":\"operators/a/vessels/v" + std::to_string(i) + "\"},";
  json += "{}]}";
  auto gz = Gzip(json, 1);
  ASSERT_TRUE(gz.ok()) << gz.status();
  ASSERT_GE(gz->size(), 18u);
  EXPECT_EQ(static_cast<unsigned char>((*gz)[0]), 0x1f);
  EXPECT_EQ(static_cast<unsigned char>((*gz)[1]), 0x8b);
  EXPECT_LT(gz->size(), json.size() / 4);  // repetitive JSON compresses well
  EXPECT_EQ(Gunzip(*gz), json);
  EXPECT_EQ(*Gzip(json, 1), *gz);
  auto empty = Gzip("", 1);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(Gunzip(*empty), "");
}

}  // namespace
}  // namespace hh::rest
