#include "daemon/routes/render_cache.h"

namespace brdfmap::service {

std::shared_ptr<const std::string> RenderCache::get(const std::string& key, std::string* etag) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_.find(key);
  if (it == index_.end()) return nullptr;
  entries_.splice(entries_.begin(), entries_, it->second);
  if (etag) *etag = it->second->etag;
  return it->second->value;
}

void RenderCache::put(const std::string& key, std::shared_ptr<const std::string> value,
                      std::string etag) {
  if (!value) return;
  const std::size_t size = key.size() + value->size();
  std::lock_guard<std::mutex> lock(mutex_);
  if (size > budget_) return;
  if (const auto it = index_.find(key); it != index_.end()) {
    bytes_ -= it->second->key.size() + it->second->value->size();
    entries_.erase(it->second);
    index_.erase(it);
  }
  entries_.push_front(Entry{key, std::move(value), std::move(etag)});
  index_[key] = entries_.begin();
  bytes_ += size;
  while (bytes_ > budget_ && !entries_.empty()) {
    const Entry& last = entries_.back();
    bytes_ -= last.key.size() + last.value->size();
    index_.erase(last.key);
    entries_.pop_back();
  }
}

void RenderCache::erase_prefix(const std::string& prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (it->key.compare(0, prefix.size(), prefix) == 0) {
      bytes_ -= it->key.size() + it->value->size();
      index_.erase(it->key);
      it = entries_.erase(it);
    } else {
      ++it;
    }
  }
}

std::size_t RenderCache::bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bytes_;
}

}  // namespace brdfmap::service
