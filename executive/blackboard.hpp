// The blackboard: typed named values shared by the nodes of one scope.
//
// Each mission file (the top one and every `subtree` include) gets its own
// scope. A subtree scope sees only its own entries; a name the including file
// remaps (`remap: {target: "{dock_target}"}`) is an alias of the outer entry,
// so reads and writes go through to it. Nothing else leaks in or out.
//
// Nodes rarely touch the Blackboard directly: they read parameters through
// Input<T> and write through Output<T> (node.hpp), which cache the entry they
// resolve to. Entries are never erased, so cached pointers stay valid.
//
// Types are checked: an entry keeps the type of its first value, and writing
// or reading it as another type throws NodeFailure("blackboard_type"); the
// only conversion is reading an int entry as double.
//
// When a node fails first (it originates a FailureReason), the reason is
// written to `failure_code`, `failure_message` and `failure_node` in its scope
// and every enclosing scope, so missions can branch on the last failure.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "executive/status.hpp"
#include "executive/value.hpp"

namespace dock6d::exec {

class Blackboard {
 public:
  using Entry = Value;

  // `parent` is the enclosing scope (only failure records go up to it).
  explicit Blackboard(Blackboard* parent = nullptr) : parent_(parent) {}
  Blackboard(const Blackboard&) = delete;
  Blackboard& operator=(const Blackboard&) = delete;

  // Makes `key` here an alias of `outer_key` in `outer`.
  void remap(std::string key, Blackboard& outer, std::string outer_key);

  // The entry `key` resolves to (through remaps), or nullptr if it has no value yet.
  Entry* find(std::string_view key);
  const Entry* find(std::string_view key) const;
  // The entry `key` resolves to, created empty if missing.
  Entry& ensure(std::string_view key);

  bool contains(std::string_view key) const { return find(key) != nullptr; }

  // Writes `value`; throws NodeFailure("blackboard_type") if the entry holds another type.
  template <class T>
  void set(std::string_view key, T value) {
    set_value(key, make_value(std::move(value)));
  }
  void set_value(std::string_view key, Value value);

  // The value of `key` as T; throws NodeFailure("blackboard_missing") or
  // NodeFailure("blackboard_type").
  template <class T>
  const T& get(std::string_view key) const {
    const Entry* e = find(key);
    if (!e) throw_missing(key);
    if (const T* p = e->get_if<T>()) return *p;
    throw_type(key, *e, ValueTraits<T>::name);
  }
  // The value of `key` as T, or nullptr if missing or of another type.
  template <class T>
  const T* get_if(std::string_view key) const {
    const Entry* e = find(key);
    return e ? e->get_if<T>() : nullptr;
  }

  // Names with a value in this scope (local and remapped), sorted.
  std::vector<std::string> keys() const;
  Blackboard* parent() const { return parent_; }

  // Writes failure_code/failure_message/failure_node here and in all enclosing scopes.
  void record_failure(const FailureReason& reason);

  [[noreturn]] static void throw_missing(std::string_view key);
  [[noreturn]] static void throw_type(std::string_view key, const Entry& e,
                                      std::string_view wanted);

 private:
  Blackboard* parent_;
  std::map<std::string, Entry, std::less<>> entries_;
  std::map<std::string, std::pair<Blackboard*, std::string>, std::less<>> remaps_;
};

// Names always present in every scope (written when a node fails).
inline constexpr std::string_view kFailureCodeKey = "failure_code";
inline constexpr std::string_view kFailureMessageKey = "failure_message";
inline constexpr std::string_view kFailureNodeKey = "failure_node";

}  // namespace dock6d::exec
