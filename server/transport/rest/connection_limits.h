// ConnectionLimits: the HTTP front end's admission counters: open connections in total and per
// client IP, and connections per API key (the Authorization header value). Requests in flight
// per key are in_flight_budget.h.
//
// Contract:
// - Every limit <= 0 means "no limit". An empty key is never counted or limited.
// - OpenConnection counts a connection from `ip` and returns kNone, or counts nothing and says
//   which limit refused it; every kNone must be paired with one CloseConnection(ip).
// - BindKey moves one connection from old_key to new_key (either may be empty) and returns true,
//   or returns false and changes nothing when new_key already has max_connections_per_key
//   connections. Pair every key still bound with one UnbindKey when the connection ends.
// - Thread-safe; entries whose counts reach zero are removed, so memory follows what is open.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_CONNECTION_LIMITS_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_CONNECTION_LIMITS_H_

#include <mutex>
#include <string>
#include <unordered_map>

namespace hh::rest {

struct ConnectionLimitOptions {
  int max_connections = 0;
  int max_connections_per_ip = 0;
  int max_connections_per_key = 0;
};

class ConnectionLimits {
 public:
  enum class Refusal { kNone, kServerFull, kIpFull };

  explicit ConnectionLimits(ConnectionLimitOptions options) : options_(options) {}

  Refusal OpenConnection(const std::string& ip);
  void CloseConnection(const std::string& ip);
  bool BindKey(const std::string& old_key, const std::string& new_key);
  void UnbindKey(const std::string& key);

  int connections() const;
  int connections_from(const std::string& ip) const;
  int connections_of_key(const std::string& key) const;

 private:
  static void Decrement(std::unordered_map<std::string, int>& counts, const std::string& k);
  static int Get(const std::unordered_map<std::string, int>& counts, const std::string& k);

  const ConnectionLimitOptions options_;
  mutable std::mutex mu_;
  int total_ = 0;
  std::unordered_map<std::string, int> per_ip_;
  std::unordered_map<std::string, int> per_key_connections_;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_CONNECTION_LIMITS_H_
