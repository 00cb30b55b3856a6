#include "daemon/routes/render_cache.h"

namespace brdfmap::service {

std::shared_ptr<const std::string> RenderCache::get(const std::string& key) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_.find(key);
  if (it == index_.end()) return nullptr;
  entries_.splice(entries_.begin(), entries_, it->second);
  return it->second->second;
}

void RenderCache::put(const std::string& key, std::shared_ptr<const std::string> value) {
  if (!value) return;
  const std::size_t size = key.size() + value->size();
  std::lock_guard<std::mutex> lock(mutex_);
  if (size > budget_) return;
  if (const auto it = index_.find(key); it != index_.end()) {
    bytes_ -= it->second->first.size() + it->second->second->size();
    entries_.erase(it->second);
    index_.erase(it);
  }
  entries_.emplace_front(key, std::move(value));
  index_[key] = entries_.begin();
  bytes_ += size;
  while (bytes_ > budget_ && !entries_.empty()) {
    const Entry& last = entries_.back();
    bytes_ -= last.first.size() + last.second->size();
    index_.erase(last.first);
    entries_.pop_back();
  }
}

void RenderCache::erase_prefix(const std::string& prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (it->first.compare(0, prefix.size(), prefix) == 0) {
      bytes_ -= it->first.size() + it->second->size();
      index_.erase(it->first);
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
