#include <filesystem>
#include <fstream>
#include <string>

#include "gtest/gtest.h"
#include "storage/hash.h"
#include "tests/temp_dir.h"

namespace hh::storage {
namespace {

namespace fs = std::filesystem;

// Reference values from the xxHash library (libxxhash 0.8.1, XXH64(data, len, 0)).
TEST(StorageHashTest, MatchesReferenceXxh64) {
  EXPECT_EQ(Xxh64("", 0), 0xef46db3751d8e999ULL);
  EXPECT_EQ(Xxh64("a", 1), 0xd24ec4f1a98c6e5bULL);
  EXPECT_EQ(Xxh64("abc", 3), 0x44bc2cf5ad770999ULL);
  std::string long_text;
  for (int i = 0; i < 3; ++i) {
    long_text += "Hello, world! This is a longer test string for xxh64 hashing 0123456789";
  }
  ASSERT_EQ(long_text.size(), 213u);
  EXPECT_EQ(Xxh64(long_text.data(), long_text.size()), 0x1eacb659e45c84e3ULL);
  EXPECT_EQ(HashToHex(0xabcULL), "0000000000000abc");
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(StorageHashTest, HashFilesDependsOnContentAndOrder) {
  const std::string dir = test::TestTempDir();
  Write(dir + "/a", "first step");
  Write(dir + "/b", "second step");
  Write(dir + "/c", "first step");
  auto ab = HashFiles({dir + "/a", dir + "/b"});
  auto ba = HashFiles({dir + "/b", dir + "/a"});
  auto cb = HashFiles({dir + "/c", dir + "/b"});
  ASSERT_TRUE(ab.ok() && ba.ok() && cb.ok());
  EXPECT_EQ(ab->size(), 16u);
  EXPECT_NE(*ab, *ba);
  EXPECT_EQ(*ab, *cb);  // same bytes under another name
  // Moving bytes across the file boundary changes the hash.
  Write(dir + "/a2", "first ste");
  Write(dir + "/b2", "psecond step");
  EXPECT_NE(*HashFiles({dir + "/a2", dir + "/b2"}), *ab);
  EXPECT_EQ(*HashFile(dir + "/a"), Xxh64("first step", 10));
  Write(dir + "/b", "second step!");
  EXPECT_NE(*HashFiles({dir + "/a", dir + "/b"}), *ab);
  EXPECT_EQ(HashFiles({dir + "/nope"}).status().code(), absl::StatusCode::kNotFound);
  EXPECT_FALSE(HashFiles({}).ok());
}

}  // namespace
}  // namespace hh::storage
