// Immutable maps for the published serving state (snapshot.h): a change makes a new map that
// shares everything it did not change, so publishing a new snapshot after one change costs
// pointer copies, not copies of every mission and vessel.
//
// Contract:
// - NamedMap<T>: shared_ptr<const T> entries keyed and sorted by T::name(), in one shared vector
//   of pointers. Lookups are binary searches; iteration is in name order. With() / Without()
//   return a changed map (one copy of the pointer vector; the entries themselves are shared)
//   and leave this one as it was. SameAs() tells whether two maps are the same published
//   version (not merely equal).
// - SharedMap<K, V>: a std::map behind a shared_ptr, for small maps that change rarely (Set and
//   Erase copy the map; copying a SharedMap copies the pointer).
// - Both are values: copies are cheap and never see later changes of the original. at() throws
//   std::out_of_range for a missing key, like std::map::at. Not thread-safe for writes; a
//   published (const) map is safe to read from any thread.
#ifndef HITCHHIKE_SERVER_SERVING_IMMUTABLE_MAPS_H_
#define HITCHHIKE_SERVER_SERVING_IMMUTABLE_MAPS_H_

#include <algorithm>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hh::serving {

template <typename T>
class NamedMap {
 public:
  using Ptr = std::shared_ptr<const T>;
  using const_iterator = typename std::vector<Ptr>::const_iterator;

  NamedMap() : items_(std::make_shared<const std::vector<Ptr>>()) {}
  // From entries sorted by name with unique names (e.g. built by iterating another NamedMap).
  static NamedMap FromSorted(std::vector<Ptr> items) {
    return NamedMap(std::make_shared<const std::vector<Ptr>>(std::move(items)));
  }

  size_t size() const { return items_->size(); }
  bool empty() const { return items_->empty(); }
  const_iterator begin() const { return items_->begin(); }
  const_iterator end() const { return items_->end(); }

  // nullptr when absent.
  Ptr Get(std::string_view name) const {
    const auto it = Find(name);
    return it == end() ? nullptr : *it;
  }
  size_t count(std::string_view name) const { return Find(name) == end() ? 0 : 1; }
  const T& at(std::string_view name) const {
    const auto it = Find(name);
    if (it == end()) throw std::out_of_range("NamedMap::at: no " + std::string(name));
    return **it;
  }

  // This map with `item` inserted, or replacing the entry of its name.
  NamedMap With(Ptr item) const {
    auto out = std::make_shared<std::vector<Ptr>>();
    out->reserve(size() + 1);
    const auto pos = LowerBound(item->name());
    out->insert(out->end(), begin(), pos);
    const bool replace = pos != end() && (*pos)->name() == item->name();
    out->push_back(std::move(item));
    out->insert(out->end(), replace ? pos + 1 : pos, end());
    return NamedMap(std::move(out));
  }
  // This map without the entry of `name` (the same map when there is none).
  NamedMap Without(std::string_view name) const {
    const auto it = Find(name);
    if (it == end()) return *this;
    auto out = std::make_shared<std::vector<Ptr>>();
    out->reserve(size() - 1);
    out->insert(out->end(), begin(), it);
    out->insert(out->end(), it + 1, end());
    return NamedMap(std::move(out));
  }

  bool SameAs(const NamedMap& other) const { return items_ == other.items_; }

 private:
  explicit NamedMap(std::shared_ptr<const std::vector<Ptr>> items) : items_(std::move(items)) {}
  const_iterator LowerBound(std::string_view name) const {
    return std::lower_bound(begin(), end(), name,
                            [](const Ptr& p, std::string_view n) { return p->name() < n; });
  }
  const_iterator Find(std::string_view name) const {
    const auto it = LowerBound(name);
    return it != end() && (*it)->name() == name ? it : end();
  }

  std::shared_ptr<const std::vector<Ptr>> items_;
};

template <typename K, typename V>
class SharedMap {
 public:
  using Map = std::map<K, V>;
  using const_iterator = typename Map::const_iterator;

  SharedMap() : map_(std::make_shared<const Map>()) {}

  size_t size() const { return map_->size(); }
  bool empty() const { return map_->empty(); }
  const_iterator begin() const { return map_->begin(); }
  const_iterator end() const { return map_->end(); }
  const_iterator find(const K& k) const { return map_->find(k); }
  size_t count(const K& k) const { return map_->count(k); }
  const V& at(const K& k) const { return map_->at(k); }

  void Set(const K& k, V v) {
    auto out = std::make_shared<Map>(*map_);
    (*out)[k] = std::move(v);
    map_ = std::move(out);
  }
  void Erase(const K& k) {
    if (!map_->count(k)) return;
    auto out = std::make_shared<Map>(*map_);
    out->erase(k);
    map_ = std::move(out);
  }

 private:
  std::shared_ptr<const Map> map_;
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_IMMUTABLE_MAPS_H_
