#include "server/transport/rest/connection_limits.h"

namespace hh::rest {

void ConnectionLimits::Decrement(std::unordered_map<std::string, int>& counts,
                                 const std::string& k) {
  auto it = counts.find(k);
  if (it == counts.end()) return;
  if (--it->second <= 0) counts.erase(it);
}

int ConnectionLimits::Get(const std::unordered_map<std::string, int>& counts,
                          const std::string& k) {
  auto it = counts.find(k);
  return it == counts.end() ? 0 : it->second;
}

ConnectionLimits::Refusal ConnectionLimits::OpenConnection(const std::string& ip) {
  std::lock_guard<std::mutex> lock(mu_);
  if (options_.max_connections > 0 && total_ >= options_.max_connections) {
    return Refusal::kServerFull;
  }
  int& n = per_ip_[ip];
  if (options_.max_connections_per_ip > 0 && n >= options_.max_connections_per_ip) {
    if (n == 0) per_ip_.erase(ip);
    return Refusal::kIpFull;
  }
  ++n;
  ++total_;
  return Refusal::kNone;
}

void ConnectionLimits::CloseConnection(const std::string& ip) {
  std::lock_guard<std::mutex> lock(mu_);
  if (per_ip_.count(ip) == 0) return;
  Decrement(per_ip_, ip);
  --total_;
}

bool ConnectionLimits::BindKey(const std::string& old_key, const std::string& new_key) {
  if (old_key == new_key) return true;
  std::lock_guard<std::mutex> lock(mu_);
  if (!new_key.empty()) {
    if (options_.max_connections_per_key > 0 &&
        Get(per_key_connections_, new_key) >= options_.max_connections_per_key) {
      return false;
    }
    ++per_key_connections_[new_key];
  }
  if (!old_key.empty()) Decrement(per_key_connections_, old_key);
  return true;
}

void ConnectionLimits::UnbindKey(const std::string& key) {
  if (key.empty()) return;
  std::lock_guard<std::mutex> lock(mu_);
  Decrement(per_key_connections_, key);
}

int ConnectionLimits::connections() const {
  std::lock_guard<std::mutex> lock(mu_);
  return total_;
}

int ConnectionLimits::connections_from(const std::string& ip) const {
  std::lock_guard<std::mutex> lock(mu_);
  return Get(per_ip_, ip);
}

int ConnectionLimits::connections_of_key(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mu_);
  return Get(per_key_connections_, key);
}

}  // namespace hh::rest
