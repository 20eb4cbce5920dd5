// JSON text -> a tree the caller owns from the first byte -> freed without allocating. Header-only, in the base layer
// (engine/base/README.md) for engine/ and nn/ alike (each links nlohmann-json itself; neither includes the other).
//
// Why: nlohmann's ~basic_json is noexcept, yet it frees a tree by moving every child of an array or object into a
// heap-allocated std::vector first (it avoids recursion that way). Under a memory limit that allocation throws
// std::bad_alloc inside the destructor, and the process aborts instead of reporting the failure: a 200 MB trace line's
// million-entry "actions" array, freed as the parse unwinds, was enough. So:
//   - ParseInto builds the tree with nlohmann's own DOM builder behind its SAX interface, into a root the caller
//     holds, so that a failure half-way (a syntax error, std::bad_alloc) leaves the part built so far with the
//     caller, not in a local of nlohmann's parse() that is destroyed during the unwinding;
//   - Teardown empties a tree leaves first, so that every destructor that then runs sees only empty containers and
//     scalars, and reserve(0) allocates nothing; OwnedJson does it on every way out of a scope;
//   - the nesting is bounded while parsing (Teardown recurses once per level), and duplicate keys, which nlohmann
//     would silently merge (the last one wins), can be reported.
#pragma once

#include <cstddef>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gridppo::support {

// Frees what j holds, leaves first, without allocating. Safe on any tree whose depth the stack can take (trees from
// ParseInto are bounded by its max_depth).
template <typename Json>
void Teardown(Json& j) noexcept {
  if (j.is_array()) {
    for (Json& child : j) Teardown(child);
    j.template get_ref<typename Json::array_t&>().clear();
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) Teardown(it.value());
    j.template get_ref<typename Json::object_t&>().clear();
  }
}

// A JSON value that is torn down (not merely destroyed) whatever way its scope ends.
template <typename Json>
struct OwnedJson {
  Json value;
  OwnedJson() = default;
  OwnedJson(const OwnedJson&) = delete;
  OwnedJson& operator=(const OwnedJson&) = delete;
  ~OwnedJson() { Teardown(value); }
};

// Called with the key seen twice and the keys of the objects that enclose it, outermost first; throws to refuse.
using DuplicateKeyHandler = std::function<void(const std::string& key, const std::vector<std::string>& path)>;

// Thrown when objects and arrays nest deeper than ParseInto's max_depth; what() is "nested deeper than N levels".
class NestingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
template <typename Json>
class BoundedDomSax : public nlohmann::detail::json_sax_dom_parser<Json> {
  using Base = nlohmann::detail::json_sax_dom_parser<Json>;

 public:
  BoundedDomSax(Json& tree, int max_depth, const DuplicateKeyHandler* on_duplicate)
      : Base(tree, true), max_depth_(max_depth), on_duplicate_(on_duplicate) {}
  bool start_object(std::size_t n) {
    Enter();
    if (on_duplicate_ != nullptr) keys_.emplace_back();
    return Base::start_object(n);
  }
  bool end_object() {
    --depth_;
    if (on_duplicate_ != nullptr) {
      keys_.pop_back();
      if (path_.size() > keys_.size()) path_.resize(keys_.size());
    }
    return Base::end_object();
  }
  bool start_array(std::size_t n) {
    Enter();
    return Base::start_array(n);
  }
  bool end_array() {
    --depth_;
    return Base::end_array();
  }
  bool key(typename Json::string_t& k) {
    if (on_duplicate_ != nullptr) {
      // path_ holds the key under which each open object sits: the last key of every enclosing object.
      path_.resize(keys_.size() - 1);
      if (!keys_.back().insert(k).second) (*on_duplicate_)(k, path_);
      path_.push_back(k);
    }
    return Base::key(k);
  }

 private:
  void Enter() {
    if (++depth_ > max_depth_) throw NestingError("nested deeper than " + std::to_string(max_depth_) + " levels");
  }
  int depth_ = 0;
  int max_depth_;
  const DuplicateKeyHandler* on_duplicate_;
  std::vector<std::set<std::string>> keys_;  // per open object, when duplicates are looked for
  std::vector<std::string> path_;
};
}  // namespace detail

// Parses [first, last) as one JSON value into root (a null value of the caller's, best an OwnedJson's), throwing
// Json::parse_error as Json::parse does, NestingError beyond max_depth levels, whatever on_duplicate throws, and
// std::bad_alloc; whatever it throws, root holds what was built and Teardown frees it.
template <typename Json, typename It>
void ParseInto(Json& root, It first, It last, int max_depth, const DuplicateKeyHandler* on_duplicate = nullptr) {
  detail::BoundedDomSax<Json> sax(root, max_depth, on_duplicate);
  Json::sax_parse(first, last, &sax);
}

}  // namespace gridppo::support
