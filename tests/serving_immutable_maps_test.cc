// NamedMap and SharedMap (immutable_maps.h): sorted by name, With/Without/Set/Erase leave the
// original as it was and share every entry they did not change, SameAs tells published versions
// apart, at() throws for a missing key.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/serving/immutable_maps.h"

namespace hh::serving {
namespace {

struct Item {
  std::string n;
  int value = 0;
  const std::string& name() const { return n; }
};

std::shared_ptr<const Item> MakeItem(const std::string& n, int v) {
  return std::make_shared<const Item>(Item{n, v});
}

std::vector<std::string> Names(const NamedMap<Item>& m) {
  std::vector<std::string> out;
  for (const auto& p : m) out.push_back(p->name());
  return out;
}

TEST(NamedMap, WithInsertsInNameOrderAndReplacesByName) {
  NamedMap<Item> m;
  EXPECT_TRUE(m.empty());
  m = m.With(MakeItem("b", 1)).With(MakeItem("d", 2)).With(MakeItem("a", 3)).With(MakeItem("c", 4));
  EXPECT_EQ(Names(m), (std::vector<std::string>{"a", "b", "c", "d"}));
  const NamedMap<Item> replaced = m.With(MakeItem("c", 40));
  EXPECT_EQ(replaced.size(), 4u);
  EXPECT_EQ(replaced.at("c").value, 40);
  EXPECT_EQ(m.at("c").value, 4);  // the original is unchanged
  EXPECT_EQ(replaced.Get("zz"), nullptr);
  EXPECT_EQ(replaced.count("a"), 1u);
  EXPECT_EQ(replaced.count("zz"), 0u);
  EXPECT_THROW(replaced.at("zz"), std::out_of_range);
}

TEST(NamedMap, AChangeSharesTheOtherEntriesAndIsANewVersion) {
  const NamedMap<Item> m = NamedMap<Item>().With(MakeItem("a", 1)).With(MakeItem("b", 2));
  const NamedMap<Item> copy = m;
  EXPECT_TRUE(copy.SameAs(m));
  const NamedMap<Item> changed = m.With(MakeItem("b", 3));
  EXPECT_FALSE(changed.SameAs(m));
  EXPECT_EQ(changed.Get("a"), m.Get("a"));  // the same entry, not a copy of it
  EXPECT_NE(changed.Get("b"), m.Get("b"));
  const NamedMap<Item> without = changed.Without("a");
  EXPECT_EQ(Names(without), std::vector<std::string>{"b"});
  EXPECT_EQ(Names(changed), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(without.Without("nope").SameAs(without));  // nothing to remove: the same map
  const NamedMap<Item> built = NamedMap<Item>::FromSorted({MakeItem("x", 1), MakeItem("y", 2)});
  EXPECT_EQ(built.at("y").value, 2);
  EXPECT_EQ(built.Get("x")->value, 1);
}

TEST(SharedMap, SetAndEraseCopyOnWrite) {
  SharedMap<int, std::string> m;
  m.Set(2, "two");
  m.Set(1, "one");
  const SharedMap<int, std::string> before = m;
  m.Set(2, "deux");
  m.Erase(1);
  m.Erase(7);  // absent: nothing happens
  EXPECT_EQ(m.size(), 1u);
  EXPECT_EQ(m.at(2), "deux");
  EXPECT_EQ(m.count(1), 0u);
  EXPECT_EQ(m.find(1), m.end());
  EXPECT_EQ(before.size(), 2u);
  EXPECT_EQ(before.at(2), "two");
  EXPECT_EQ(before.begin()->second, "one");
  EXPECT_THROW(before.at(3), std::out_of_range);
}

}  // namespace
}  // namespace hh::serving
