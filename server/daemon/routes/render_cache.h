// RenderCache: least-recently-used cache of rendered bytes (previews, plots, tables) under a
// byte budget. Renders are deterministic, so the same key always maps to the same bytes. Values
// are shared, never copied: every connection sending a cached render refers to one buffer.
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

namespace brdfmap::service {

class RenderCache {
 public:
  /// `budget_bytes` 0 disables the cache.
  explicit RenderCache(std::size_t budget_bytes) : budget_(budget_bytes) {}

  /// The cached bytes (shared with the cache and other readers); null when absent. `etag`,
  /// when given, receives the entity tag stored with them ("" when none was).
  std::shared_ptr<const std::string> get(const std::string& key, std::string* etag = nullptr);
  /// Stores a value and its entity tag (computed once when the value is made, so a cached
  /// body is not hashed again at every request); values larger than the budget are not kept.
  void put(const std::string& key, std::shared_ptr<const std::string> value, std::string etag = "");
  void put(const std::string& key, const std::string& value) {
    put(key, std::make_shared<const std::string>(value));
  }
  /// Drops every entry whose key starts with `prefix` (a deleted job's renders).
  void erase_prefix(const std::string& prefix);
  std::size_t bytes() const;

 private:
  struct Entry {
    std::string key;
    std::shared_ptr<const std::string> value;
    std::string etag;
  };
  std::size_t budget_;
  std::size_t bytes_ = 0;
  mutable std::mutex mutex_;
  std::list<Entry> entries_;  ///< most recently used first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
};

}  // namespace brdfmap::service
