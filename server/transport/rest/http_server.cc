// Over 600 lines on purpose: the session template (plain and TLS streams), the accept loop and
// HttpServer's methods share Impl and this file's helpers. Splitting them would put the session
// template in an internal header that every part includes, and Beast's composed operations, the
// most expensive code in the tree to compile, would be instantiated once per part.
#include "server/transport/rest/http_server.h"

#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "absl/hash/hash.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "server/serving/errors.h"
#include "server/transport/rest/connection_limits.h"
#include "server/transport/rest/gzip_body.h"
#include "server/transport/rest/http_beast.h"
#include "server/transport/rest/http_request_reader.h"
#include "server/transport/rest/in_flight_budget.h"
#include "server/transport/rest/worker_pool.h"

namespace hh::rest {
namespace {

namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace net = boost::asio;
namespace ssl = boost::asio::ssl;
using tcp = boost::asio::ip::tcp;
using Clock = std::chrono::steady_clock;

absl::Status StatusForHttp(int http) {
  switch (http) {
    case 400:
      return absl::InvalidArgumentError("malformed HTTP request");
    case 404:
      return absl::NotFoundError("no route matches the request path");
    case 413:
      return absl::ResourceExhaustedError("request body too large");
    case 414:
      return absl::InvalidArgumentError("request URI too long");
    default:
      return absl::UnknownError(absl::StrCat("HTTP ", http));
  }
}

std::string ReasonForHttp(int http) {
  switch (http) {
    case 400:
      return "MALFORMED_REQUEST";
    case 404:
      return "ROUTE_NOT_FOUND";
    case 413:
      return "REQUEST_TOO_LARGE";
    default:
      return absl::StrCat("HTTP_", http);
  }
}

RestResponse Internal(absl::string_view what) {
  return ErrorResponse(WithErrorInfo(absl::InternalError(what), "INTERNAL"));
}

std::chrono::steady_clock::duration Seconds(double s) {
  if (!(s > 0)) s = 0.001;
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::min(s, 1e7)));
}

// The whole canned response for a connection refused at accept (plain HTTP only).
std::string CannedRefusal(int status, absl::string_view reason, absl::string_view message) {
  RestResponse r = Refusal(status, reason, message);
  std::string out = absl::StrCat("HTTP/1.1 ", status,
                                 status == 429 ? " Too Many Requests" : " Service Unavailable",
                                 "\r\nContent-Type: ", r.content_type,
                                 "\r\nContent-Length: ", r.body.size(), "\r\nConnection: close");
  for (const auto& [name, value] : r.headers) absl::StrAppend(&out, "\r\n", name, ": ", value);
  absl::StrAppend(&out, "\r\n\r\n", r.body);
  return out;
}

// The key a request's in-flight slot is counted under: its Authorization value, or for a request
// without one its client address ("\n" cannot start a header value, so the two never collide).
std::string BudgetKey(const std::string& authorization, const std::string& ip) {
  return authorization.empty() ? absl::StrCat("\n", ip) : authorization;
}

}  // namespace

int WorkersPerKey(int max_workers_per_key, int worker_threads) {
  if (max_workers_per_key >= 0) return max_workers_per_key;
  if (worker_threads <= 1) return 1;
  return worker_threads - std::max(1, worker_threads / 4);
}

// A connection (or a refusal being written) the server may have to close at Shutdown.
class SessionBase {
 public:
  virtual ~SessionBase() = default;
  // Thread-safe: closes the connection unless a request on it is being handled.
  virtual void Stop() = 0;
};

struct HttpServer::Impl {
  Impl(HttpServer* owner, const HttpServerOptions& o)
      : owner(owner),
        options(o),
        limits{o.max_header_bytes, o.max_request_body_bytes},
        ioc(std::max(1, o.io_threads)),
        acceptor(net::make_strand(ioc)),
        accept_retry(acceptor.get_executor()),
        conns(ConnectionLimitOptions{o.max_connections, o.max_connections_per_ip,
                                     o.max_connections_per_key}),
        budget(o.max_in_flight_per_key) {}

  RestResponse Serve(const RestRequest& r, std::string* route) const {
    return owner->Serve(r, route);
  }
  bool OnLoop(const RestRequest& r) const { return owner->OnLoop(r); }
  void Observe(const std::string& route, int status, Clock::time_point t0) const {
    owner->Observe(route, status, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  void ObserveRefusal(const std::string& method, const std::string& path, int status) const {
    owner->ObserveRefusal(method, path, status);
  }

  uint64_t Register(const std::shared_ptr<SessionBase>& s) {
    std::lock_guard<std::mutex> lock(mu);
    const uint64_t id = ++next_id;
    sessions.emplace(id, s);
    return id;
  }
  void Unregister(uint64_t id) {
    {
      std::lock_guard<std::mutex> lock(mu);
      sessions.erase(id);
    }
    cv.notify_all();
  }

  void DoAccept();
  void OnAccept(tcp::socket socket);

  HttpServer* const owner;
  const HttpServerOptions options;
  const HttpLimits limits;
  net::io_context ioc;
  std::optional<ssl::context> tls;
  tcp::acceptor acceptor;
  net::steady_timer accept_retry;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work;
  std::vector<std::thread> threads;
  std::unique_ptr<WorkerPool> workers;
  ConnectionLimits conns;
  InFlightBudget budget;
  std::atomic<int64_t> reads_over_budget{0};
  std::atomic<bool> stopping{false};
  bool stopped = false;
  std::mutex mu;
  std::condition_variable cv;
  uint64_t next_id = 0;
  std::unordered_map<uint64_t, std::weak_ptr<SessionBase>> sessions;  // Guarded by mu.
};

namespace {

using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

// Writes a canned refusal, half-closes, drains what the client still sends for up to a second
// (so that the client reads the refusal instead of a reset), then closes.
class Refuser : public SessionBase, public std::enable_shared_from_this<Refuser> {
 public:
  Refuser(HttpServer::Impl* impl, tcp::socket socket, std::string response)
      : impl_(impl), stream_(std::move(socket)), response_(std::move(response)) {}
  ~Refuser() override { impl_->Unregister(id_); }

  void Start(uint64_t id) {
    id_ = id;
    stream_.expires_after(std::chrono::seconds(1));
    net::async_write(stream_, net::buffer(response_),
                     [self = shared_from_this()](beast::error_code ec, size_t) {
                       if (ec) return self->Close();
                       self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
                       self->Drain();
                     });
  }
  void Stop() override {
    net::post(stream_.get_executor(), [self = shared_from_this()] { self->Close(); });
  }

 private:
  void Drain() {
    stream_.async_read_some(net::buffer(sink_),
                            [self = shared_from_this()](beast::error_code ec, size_t) {
                              if (ec) return self->Close();
                              self->Drain();
                            });
  }
  void Close() {
    beast::error_code ec;
    stream_.socket().close(ec);
  }

  HttpServer::Impl* const impl_;
  beast::tcp_stream stream_;
  std::string response_;
  char sink_[512];
  uint64_t id_ = 0;
};

template <class Stream>
class Session : public SessionBase, public std::enable_shared_from_this<Session<Stream>> {
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

 public:
  Session(HttpServer::Impl* impl, Stream stream, std::string ip, std::string peer)
      : impl_(impl), stream_(std::move(stream)), ip_(std::move(ip)), peer_(std::move(peer)) {}
  ~Session() override {
    ReleaseSlot();
    impl_->conns.UnbindKey(key_);
    impl_->conns.CloseConnection(ip_);
    impl_->Unregister(id_);
  }

  void Start(uint64_t id) {
    id_ = id;
    if constexpr (kTls) {
      Tcp().expires_after(Seconds(impl_->options.header_timeout_s));
      stream_.async_handshake(ssl::stream_base::server,
                              [self = this->shared_from_this()](beast::error_code ec) {
                                if (ec) return self->CloseNow();
                                self->ReadRequest();
                              });
    } else {
      ReadRequest();
    }
  }

  void Stop() override {
    net::post(stream_.get_executor(), [self = this->shared_from_this()] {
      if (self->park_ == Park::kReader) {
        // Parked before its next request was read: out of its key's queue, then closed. When
        // the cancel comes too late, OnSlot is on its way and closes it (the server is stopping).
        if (self->impl_->budget.Cancel(self->ticket_)) {
          self->park_ = Park::kNone;
          self->ticket_ = 0;
          self->CloseNow();
        }
        return;
      }
      if (!self->busy_) self->CloseNow();  // A parked request is busy: it runs, then closes.
    });
  }

 private:
  beast::tcp_stream& Tcp() { return beast::get_lowest_layer(stream_); }

  void ReadRequest() {
    busy_ = false;
    if (impl_->stopping) return CloseNow();
    parser_.emplace();
    ConfigureParser(impl_->limits, &*parser_);
    // A new connection: whose requests it carries is unknown until its first header is read.
    if (served_ == 0) return ReadHeader();
    if (buffer_.size() > 0) return NextRequestArrived();
    // Between two requests: idle until the next one's first bytes, then the header deadline.
    Tcp().expires_after(Seconds(impl_->options.keep_alive_timeout_s));
    stream_.async_read_some(buffer_.prepare(2048),
                            [self = this->shared_from_this()](beast::error_code ec, size_t n) {
                              if (ec) return self->CloseNow();
                              self->buffer_.commit(n);
                              self->NextRequestArrived();
                            });
  }

  // Called (from any thread) with a slot of `key` taken for this parked connection.
  InFlightBudget::Waiter SlotWaiter(const std::string& key) {
    return [self = this->shared_from_this(), key] {
      net::post(self->stream_.get_executor(), [self, key] { self->OnSlot(key); });
    };
  }

  // Backpressure: the next request of a kept-alive connection has begun to arrive; it is read
  // only with an in-flight slot of the key of the previous request. With none free the
  // connection is parked (no read, no timer, no answer) until one of that key's requests ends,
  // so a key over its budget costs the loop nothing, however many connections it keeps ready.
  void NextRequestArrived() {
    const std::string key = budget_key_;
    ticket_ = impl_->budget.Acquire(key, SlotWaiter(key));
    if (ticket_ != 0) {
      park_ = Park::kReader;
      Tcp().expires_never();
      return;
    }
    slot_key_ = key;
    ReadHeader();
  }

  // On the loop: a slot of `key` was handed to this parked connection.
  void OnSlot(const std::string& key) {
    ticket_ = 0;
    slot_key_ = key;
    const Park park = std::exchange(park_, Park::kNone);
    if (park == Park::kRequest) {
      RestRequest request = *std::move(parked_);
      parked_.reset();
      return Submit(std::move(request), parked_t0_);
    }
    if (impl_->stopping) return CloseNow();
    ReadHeader();
  }

  void ReadHeader() {
    Tcp().expires_after(Seconds(impl_->options.header_timeout_s));
    http::async_read_header(
        stream_, buffer_, *parser_,
        [self = this->shared_from_this()](beast::error_code ec, size_t) { self->OnHeader(ec); });
  }

  void OnReadError(beast::error_code ec) {
    // The client went away, a deadline passed or the socket failed: nothing to answer.
    if (ec == http::error::end_of_stream || ec == http::error::partial_message ||
        &ec.category() != &http::make_error_code(http::error::need_more).category()) {
      return CloseNow();
    }
    SendAndClose(ResponseForReadError(ec, impl_->limits));
  }

  void OnHeader(beast::error_code ec) {
    if (ec) return OnReadError(ec);
    version_ = parser_->get().version();
    if (std::optional<RestResponse> bad = CheckHeader(*parser_, impl_->limits)) {
      return SendAndClose(*std::move(bad));
    }
    std::string key = AuthorizationKey(parser_->get());
    if (!impl_->conns.BindKey(key_, key)) {
      return SendAndClose(
          Refusal(429, "TOO_MANY_CONNECTIONS", "too many connections for this API key"));
    }
    key_ = std::move(key);
    budget_key_ = BudgetKey(key_, ip_);
    if (served_ > 0 && impl_->budget.max_per_key() > 0) {
      // What the backpressure rules out, counted for the tests: a kept-alive request read while
      // the other requests of its key held the whole budget.
      const int others = impl_->budget.in_flight(budget_key_) - (slot_key_ == budget_key_ ? 1 : 0);
      if (others >= impl_->budget.max_per_key()) ++impl_->reads_over_budget;
    }
    if (parser_->is_done()) return OnRequest();
    if (WantsContinue(*parser_)) {
      auto cont =
          std::make_shared<http::response<http::empty_body>>(http::status::continue_, version_);
      Tcp().expires_after(Seconds(impl_->options.write_timeout_s));
      http::async_write(stream_, *cont,
                        [self = this->shared_from_this(), cont](beast::error_code ec, size_t) {
                          if (ec) return self->CloseNow();
                          self->ReadBody();
                        });
      return;
    }
    ReadBody();
  }

  void ReadBody() {
    Tcp().expires_after(Seconds(impl_->options.read_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = this->shared_from_this()](beast::error_code ec, size_t) {
                       if (ec) return self->OnReadError(ec);
                       self->OnRequest();
                     });
  }

  void OnRequest() {
    busy_ = true;
    ++served_;
    Tcp().expires_never();
    const Clock::time_point t0 = Clock::now();
    BeastRequest& req = parser_->get();
    const HttpServerOptions& o = impl_->options;
    keep_ = req.keep_alive() && o.keep_alive &&
            (o.keep_alive_max_count <= 0 || served_ < o.keep_alive_max_count);
    head_ = req.method() == http::verb::head;
    absl::StatusOr<RestRequest> r = ToRestRequest(req, peer_);
    if (!r.ok()) {
      ReleaseSlot();
      return Finish(ErrorResponse(WithErrorInfo(r.status(), "INVALID_QUERY_PARAMETER")),
                    "unmatched", t0);
    }
    if (impl_->OnLoop(*r)) {
      ReleaseSlot();  // Loop handlers (health) need no slot and are never parked.
      std::string route;
      RestResponse out = impl_->Serve(*r, &route);
      return Finish(std::move(out), route, t0);
    }
    if (slot_key_ != budget_key_) {
      // A new connection's first request (or one under another key): it needs its key's slot,
      // and waits parked, already read, when the key has none free.
      ReleaseSlot();
      const std::string key = budget_key_;
      ticket_ = impl_->budget.Acquire(key, SlotWaiter(key));
      if (ticket_ != 0) {
        park_ = Park::kRequest;
        parked_.emplace(*std::move(r));
        parked_t0_ = t0;
        return;
      }
      slot_key_ = key;
    }
    Submit(*std::move(r), t0);
  }

  // Holding a slot of budget_key_: the request goes to the worker pool.
  void Submit(RestRequest request, Clock::time_point t0) {
    auto self = this->shared_from_this();
    std::string method = request.method, path = request.path;
    auto task = [self, t0, request = std::move(request)] {
      std::string route;
      RestResponse out = self->impl_->Serve(request, &route);
      self->ReleaseSlot();  // Safe off the loop: while busy_ the loop leaves slot_key_ alone.
      if constexpr (!kTls) {
        // Plain HTTP: send the response from this worker when the socket takes it whole (the
        // usual case), sparing the client a wait for the loop thread; the loop then only reads
        // the next request. Safe: while busy_, no operation of the loop touches the socket.
        self->impl_->Observe(route, out.status, t0);
        if (self->impl_->stopping) self->keep_ = false;
        auto wire = std::make_shared<std::string>(self->Serialize(std::move(out)));
        const ssize_t n = ::send(self->Tcp().socket().native_handle(), wire->data(), wire->size(),
                                 MSG_NOSIGNAL | MSG_DONTWAIT);
        const size_t sent = n > 0 ? static_cast<size_t>(n) : 0;
        net::post(self->stream_.get_executor(),
                  [self, wire, sent] { self->WriteRest(wire, sent); });
        return;
      }
      net::post(self->stream_.get_executor(),
                [self, t0, route = std::move(route), out = std::move(out)]() mutable {
                  self->Finish(std::move(out), route, t0);
                });
    };
    const WorkerPool::Submit queued = impl_->workers->TrySubmit(budget_key_, std::move(task));
    if (queued != WorkerPool::Submit::kQueued) {
      ReleaseSlot();
      RestResponse refusal =
          queued == WorkerPool::Submit::kKeyFull
              ? Refusal(429, "TOO_MANY_REQUESTS_IN_FLIGHT",
                        "too many requests in flight for this API key")
              : Refusal(503, "SERVER_BUSY", "every REST worker is busy; retry later");
      impl_->ObserveRefusal(method, path, refusal.status);
      Finish(std::move(refusal), "unmatched", t0);
    }
  }

  void ReleaseSlot() {
    if (slot_key_.empty()) return;
    impl_->budget.Release(std::exchange(slot_key_, std::string()));
  }

  // Sends the response to a completed request; then the next request or a close.
  void Finish(RestResponse out, const std::string& route, Clock::time_point t0) {
    impl_->Observe(route, out.status, t0);
    if (impl_->stopping) keep_ = false;
    Write(std::move(out), /*linger=*/false);
  }

  // A refusal before the request was complete: answer, then close (draining what still comes).
  void SendAndClose(RestResponse out) {
    ReleaseSlot();
    busy_ = true;
    keep_ = false;
    head_ = false;
    impl_->Observe("unmatched", out.status, Clock::now());
    Write(std::move(out), /*linger=*/true);
  }

  std::shared_ptr<http::response<http::string_body>> Build(RestResponse out) const {
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(version_);
    res->result(static_cast<unsigned>(out.status));
    res->set(http::field::content_type, out.content_type);
    for (const auto& [name, value] : out.headers) res->set(name, value);
    res->keep_alive(keep_);
    const size_t length = out.body.size();
    if (!head_) res->body() = std::move(out.body);
    res->content_length(length);
    return res;
  }

  // The response as bytes on the wire.
  std::string Serialize(RestResponse out) const {
    std::shared_ptr<http::response<http::string_body>> res = Build(std::move(out));
    std::string wire;
    wire.reserve(res->body().size() + 256);
    http::response_serializer<http::string_body> sr(*res);
    beast::error_code ec;
    do {
      sr.next(ec, [&](beast::error_code&, const auto& buffers) {
        for (auto it = net::buffer_sequence_begin(buffers); it != net::buffer_sequence_end(buffers);
             ++it) {
          const net::const_buffer b = *it;
          wire.append(static_cast<const char*>(b.data()), b.size());
          sr.consume(b.size());
        }
      });
    } while (!ec && !sr.is_done());
    return wire;
  }

  // On the loop, after a worker sent the first `sent` bytes of `wire`: the rest, then go on.
  void WriteRest(std::shared_ptr<std::string> wire, size_t sent) {
    auto next = [self = this->shared_from_this(), wire](beast::error_code ec, size_t) {
      if (ec || !self->keep_) return self->CloseNow();
      self->ReadRequest();
    };
    if (sent >= wire->size()) return next(beast::error_code{}, 0);
    Tcp().expires_after(Seconds(impl_->options.write_timeout_s));
    net::async_write(stream_, net::buffer(wire->data() + sent, wire->size() - sent),
                     std::move(next));
  }

  void Write(RestResponse out, bool linger) {
    std::shared_ptr<http::response<http::string_body>> res = Build(std::move(out));
    Tcp().expires_after(Seconds(impl_->options.write_timeout_s));
    http::async_write(stream_, *res,
                      [self = this->shared_from_this(), res, linger](beast::error_code ec, size_t) {
                        if (ec) return self->CloseNow();
                        if (linger) return self->Linger();
                        if (!self->keep_) return self->CloseNow();
                        self->ReadRequest();
                      });
  }

  // Half-close and discard up to 1 MiB for up to 2 s, so that a client still sending its
  // (refused) body reads the response instead of a connection reset.
  void Linger() {
    busy_ = false;  // Shutdown may cut the lingering short.
    beast::error_code ec;
    Tcp().socket().shutdown(tcp::socket::shutdown_send, ec);
    Tcp().expires_after(std::chrono::seconds(2));
    linger_left_ = 1 << 20;
    sink_.resize(4096);
    Drain();
  }
  void Drain() {
    Tcp().async_read_some(net::buffer(sink_),
                          [self = this->shared_from_this()](beast::error_code ec, size_t n) {
                            if (ec || n >= self->linger_left_) return self->CloseNow();
                            self->linger_left_ -= n;
                            self->Drain();
                          });
  }

  void CloseNow() {
    ReleaseSlot();
    beast::error_code ec;
    Tcp().socket().shutdown(tcp::socket::shutdown_both, ec);
    Tcp().socket().close(ec);
  }

  HttpServer::Impl* const impl_;
  Stream stream_;
  const std::string ip_, peer_;
  beast::flat_buffer buffer_;
  std::optional<BeastParser> parser_;
  std::string key_;         // Authorization value this connection is counted under.
  std::string budget_key_;  // BudgetKey of the request being (or last) read.
  std::string slot_key_;    // The key of the in-flight slot this connection holds; "" for none.
  enum class Park { kNone, kReader, kRequest };
  Park park_ = Park::kNone;  // kReader: next request not read; kRequest: read, not handled.
  uint64_t ticket_ = 0;      // The parked connection's InFlightBudget ticket.
  std::optional<RestRequest> parked_;
  Clock::time_point parked_t0_;
  std::vector<char> sink_;
  size_t linger_left_ = 0;
  uint64_t id_ = 0;
  int served_ = 0;
  unsigned version_ = 11;
  bool busy_ = false;  // A request is being handled or its response written.
  bool keep_ = false;
  bool head_ = false;
};

}  // namespace

void HttpServer::Impl::DoAccept() {
  acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (stopping || !acceptor.is_open()) return;
    if (ec) {
      // Out of file descriptors (or another transient failure): retry shortly instead of
      // spinning; connections already open keep being served.
      accept_retry.expires_after(std::chrono::milliseconds(50));
      accept_retry.async_wait([this](beast::error_code e) {
        if (!e && !stopping) DoAccept();
      });
      return;
    }
    OnAccept(std::move(socket));
    DoAccept();
  });
}

void HttpServer::Impl::OnAccept(tcp::socket socket) {
  beast::error_code ec;
  const tcp::endpoint remote = socket.remote_endpoint(ec);
  if (ec) return;
  socket.set_option(tcp::no_delay(true), ec);
  std::string ip = remote.address().to_string();
  std::string peer = absl::StrCat(ip, ":", remote.port());
  const ConnectionLimits::Refusal refusal = conns.OpenConnection(ip);
  if (refusal != ConnectionLimits::Refusal::kNone) {
    if (tls) return;  // Cannot answer in plain text; the socket closes here.
    std::string response =
        refusal == ConnectionLimits::Refusal::kIpFull
            ? CannedRefusal(429, "TOO_MANY_CONNECTIONS", "too many connections from this address")
            : CannedRefusal(503, "TOO_MANY_CONNECTIONS", "the server has too many connections");
    auto r = std::make_shared<Refuser>(this, std::move(socket), std::move(response));
    r->Start(Register(r));
    return;
  }
  if (tls) {
    auto s = std::make_shared<Session<TlsStream>>(this, TlsStream(std::move(socket), *tls),
                                                  std::move(ip), std::move(peer));
    s->Start(Register(s));
  } else {
    auto s = std::make_shared<Session<PlainStream>>(this, PlainStream(std::move(socket)),
                                                    std::move(ip), std::move(peer));
    s->Start(Register(s));
  }
}

HttpServer::HttpServer(HttpServerOptions options, const Router* router)
    : options_(std::move(options)), router_(router) {}

HttpServer::~HttpServer() { Shutdown(); }

void HttpServer::AddRawHandler(std::string method, std::string exact_path, RawHandler handler,
                               RawHandlerMode mode) {
  raw_handlers_[absl::StrCat(method, " ", exact_path)] = Raw{std::move(handler), mode};
}

void HttpServer::SetObserver(RequestObserver observer) { observer_ = std::move(observer); }

void HttpServer::SetRefusalObserver(RefusalObserver observer) {
  refusal_observer_ = std::move(observer);
}

HttpServerStats HttpServer::Stats() const {
  HttpServerStats out;
  if (impl_ == nullptr) return out;
  out.parked_total = impl_->budget.waited_total();
  out.parked_now = impl_->budget.waiting();
  out.reads_over_budget = impl_->reads_over_budget.load();
  return out;
}

void HttpServer::ObserveRefusal(const std::string& method, const std::string& path,
                                int status) const {
  if (!refusal_observer_) return;
  std::string full;
  if (router_ != nullptr && raw_handlers_.count(absl::StrCat(method, " ", path)) == 0) {
    if (const google::protobuf::MethodDescriptor* m = router_->MethodFor(method, path)) {
      full = absl::StrCat("/", m->service()->full_name(), "/", m->name());
    }
  }
  try {
    refusal_observer_(full, status);
  } catch (...) {
  }
}

RestResponse HttpServer::HandleForTest(const RestRequest& request, std::string* route) const {
  return Dispatch(request, route);
}

bool HttpServer::OnLoop(const RestRequest& request) const {
  auto raw = raw_handlers_.find(absl::StrCat(request.method, " ", request.path));
  return raw != raw_handlers_.end() && raw->second.mode == RawHandlerMode::kOnLoop;
}

void HttpServer::Observe(const std::string& route, int status, double duration_s) const {
  if (!observer_) return;
  try {
    observer_(route, status, duration_s);
  } catch (...) {
  }
}

RestResponse HttpServer::Dispatch(const RestRequest& request, std::string* route) const {
  *route = "unmatched";
  try {
    if (request.body.size() > options_.max_request_body_bytes) {
      return ErrorResponse(WithErrorInfo(absl::ResourceExhaustedError(absl::StrCat(
                                             "request body larger than ",
                                             options_.max_request_body_bytes, " bytes")),
                                         "REQUEST_TOO_LARGE"),
                           413);
    }
    auto raw = raw_handlers_.find(absl::StrCat(request.method, " ", request.path));
    if (raw != raw_handlers_.end()) {
      *route = raw->first;
      return raw->second.handler(request);
    }
    if (router_ == nullptr) {
      return ErrorResponse(WithErrorInfo(absl::NotFoundError("no route matches the request path"),
                                         "ROUTE_NOT_FOUND"));
    }
    return router_->Handle(request, route);
  } catch (const std::exception& e) {
    return Internal(absl::StrCat("internal error: ", e.what()));
  } catch (...) {
    return Internal("internal error");
  }
}

namespace {

const std::string* Header(const RestRequest& r, absl::string_view name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return &v;
  }
  return nullptr;
}

// True when an If-None-Match value lists `etag` (weak comparison, as RFC 9110 asks) or is "*".
bool MatchesEtag(absl::string_view if_none_match, absl::string_view etag) {
  if (absl::StripAsciiWhitespace(if_none_match) == "*") return true;
  absl::string_view bare = absl::StripPrefix(etag, "W/");
  for (absl::string_view one : absl::StrSplit(if_none_match, ',')) {
    one = absl::StripPrefix(absl::StripAsciiWhitespace(one), "W/");
    if (one == bare) return true;
  }
  return false;
}

}  // namespace

RestResponse HttpServer::Serve(const RestRequest& request, std::string* route) const {
  RestResponse out;
  const std::string* origin = Header(request, "origin");
  const bool cors = !options_.cors_origin.empty() && origin != nullptr &&
                    (options_.cors_origin == "*" || *origin == options_.cors_origin);
  if (cors && request.method == "OPTIONS" &&
      Header(request, "access-control-request-method") != nullptr) {
    *route = "OPTIONS preflight";
    out.status = 204;
    out.content_type = "text/plain";
    out.headers = {{"Access-Control-Allow-Methods", "GET, HEAD, POST, PATCH, DELETE"},
                   {"Access-Control-Allow-Headers", "authorization, content-type, if-none-match"},
                   {"Access-Control-Max-Age", "600"}};
  } else {
    try {
      out = Dispatch(request, route);
    } catch (...) {
      out = Internal("internal error");
    }
  }
  if (cors) {
    out.headers.emplace_back("Access-Control-Allow-Origin",
                             options_.cors_origin == "*" ? "*" : *origin);
    out.headers.emplace_back("Access-Control-Expose-Headers", "ETag, Retry-After");
    bool varied = false;  // One Vary field: Beast keeps only the last of a repeated name.
    for (auto& [k, v] : out.headers) {
      if (absl::EqualsIgnoreCase(k, "vary")) {
        absl::StrAppend(&v, ", Origin");
        varied = true;
      }
    }
    if (!varied) out.headers.emplace_back("Vary", "Origin");
  }
  out.headers.emplace_back("X-Content-Type-Options", "nosniff");
  if (request.method == "GET" && out.status == 200) {
    std::string etag;
    for (const auto& [k, v] : out.headers) {
      if (absl::EqualsIgnoreCase(k, "etag")) etag = v;
    }
    // Our own validator, and the one of the gzipped representation of the same body.
    std::string gz_etag;
    if (etag.empty()) {
      const size_t h = absl::Hash<std::pair<absl::string_view, absl::string_view>>{}(
          {out.content_type, out.body});
      etag = absl::StrFormat("\"%016x\"", h);
      gz_etag = absl::StrFormat("\"%016x-gz\"", h);
      out.headers.emplace_back("ETag", etag);
    }
    const std::string* inm = Header(request, "if-none-match");
    if (inm != nullptr &&
        (MatchesEtag(*inm, etag) || (!gz_etag.empty() && MatchesEtag(*inm, gz_etag)))) {
      out.status = 304;
      out.body.clear();
      // A 304 repeats the validators and caching headers only.
      std::vector<std::pair<std::string, std::string>> kept;
      for (auto& h : out.headers) {
        if (!absl::EqualsIgnoreCase(h.first, "content-encoding")) kept.push_back(std::move(h));
      }
      out.headers = std::move(kept);
      return out;
    }
    // JSON answers of 1 KiB or more go gzipped to clients that accept it (level 1: ~4x smaller
    // for list answers at a fraction of a millisecond per 100 kB).
    const bool encoded = std::any_of(out.headers.begin(), out.headers.end(), [](const auto& h) {
      return absl::EqualsIgnoreCase(h.first, "content-encoding");
    });
    if (!gz_etag.empty() && !encoded && out.body.size() >= 1024 &&
        absl::StartsWith(out.content_type, "application/json")) {
      bool varied = false;
      for (auto& [k, v] : out.headers) {
        if (absl::EqualsIgnoreCase(k, "vary")) {
          absl::StrAppend(&v, ", Accept-Encoding");
          varied = true;
        }
      }
      if (!varied) out.headers.emplace_back("Vary", "Accept-Encoding");
      if (AcceptsGzip(request)) {
        if (absl::StatusOr<std::string> gz = Gzip(out.body, 1); gz.ok()) {
          out.body = *std::move(gz);
          out.headers.emplace_back("Content-Encoding", "gzip");
          for (auto& [k, v] : out.headers) {
            if (absl::EqualsIgnoreCase(k, "etag")) v = gz_etag;
          }
        }
      }
    }
  }
  if (out.status >= 400 && out.body.empty()) {
    // A raw handler's bare error: same AIP-193 shape as everything else.
    RestResponse filled = ErrorResponse(
        WithErrorInfo(StatusForHttp(out.status), ReasonForHttp(out.status)), out.status);
    out.body = std::move(filled.body);
    out.content_type = filled.content_type;
  }
  return out;
}

absl::Status HttpServer::Start() {
  if (impl_ != nullptr) return absl::FailedPreconditionError("HttpServer already started");
  const HttpServerOptions& o = options_;
  if (o.worker_threads < 1) return absl::InvalidArgumentError("worker_threads < 1");
  if (o.io_threads < 1) return absl::InvalidArgumentError("io_threads < 1");
  if (o.port < 0 || o.port > 65535) return absl::InvalidArgumentError("bad port");
  if (o.tls_cert_path.empty() != o.tls_key_path.empty()) {
    return absl::InvalidArgumentError("TLS needs both a certificate and a key");
  }
  auto impl = std::make_unique<Impl>(this, o);
  try {
    beast::error_code ec;
    if (!o.tls_cert_path.empty()) {
      impl->tls.emplace(ssl::context::tls_server);
      impl->tls->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                             ssl::context::no_sslv3 | ssl::context::no_tlsv1 |
                             ssl::context::no_tlsv1_1);
      impl->tls->use_certificate_chain_file(o.tls_cert_path, ec);
      if (!ec) impl->tls->use_private_key_file(o.tls_key_path, ssl::context::pem, ec);
      if (ec) {
        return absl::InvalidArgumentError(
            absl::StrCat("cannot load the TLS certificate or key: ", ec.message()));
      }
    }
    tcp::resolver resolver(impl->ioc);
    auto found = resolver.resolve(o.host, std::to_string(o.port),
                                  tcp::resolver::passive | tcp::resolver::numeric_service, ec);
    if (ec || found.empty()) {
      return absl::UnavailableError(absl::StrCat("cannot resolve ", o.host, ": ", ec.message()));
    }
    const tcp::endpoint endpoint = found.begin()->endpoint();
    impl->acceptor.open(endpoint.protocol(), ec);
    // SO_REUSEADDR only (no SO_REUSEPORT): a second server on the same port gets "in use".
    if (!ec) impl->acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) impl->acceptor.bind(endpoint, ec);
    if (!ec) impl->acceptor.listen(o.listen_backlog > 0 ? o.listen_backlog : 128, ec);
    if (ec) {
      return absl::UnavailableError(
          absl::StrCat("cannot bind ", o.host, ":", o.port, ": ", ec.message()));
    }
    port_ = impl->acceptor.local_endpoint(ec).port();
    impl->workers = std::make_unique<WorkerPool>(WorkerPoolOptions{
        .threads = o.worker_threads,
        .max_queued = static_cast<size_t>(std::max(0, o.max_queued_requests)),
        .max_queued_per_key = 0,  // Half of max_queued (and max_in_flight_per_key) bound it.
        .max_running_per_key = WorkersPerKey(o.max_workers_per_key, o.worker_threads)});
    impl->work.emplace(impl->ioc.get_executor());
    net::post(impl->acceptor.get_executor(), [i = impl.get()] { i->DoAccept(); });
    for (int t = 0; t < o.io_threads; ++t) {
      impl->threads.emplace_back([i = impl.get()] {
        for (;;) {
          try {
            i->ioc.run();
            return;
          } catch (...) {
            // A handler threw (e.g. bad_alloc): keep the loop alive.
          }
        }
      });
    }
  } catch (const std::exception& e) {
    return absl::UnavailableError(absl::StrCat("cannot start the HTTP server: ", e.what()));
  }
  impl_ = std::move(impl);
  return absl::OkStatus();
}

void HttpServer::Shutdown() {
  if (impl_ == nullptr || impl_->stopped) return;
  Impl& i = *impl_;
  i.stopping = true;
  net::post(i.acceptor.get_executor(), [&i] {
    beast::error_code ec;
    i.acceptor.close(ec);
    i.accept_retry.cancel();
  });
  std::unique_lock<std::mutex> lock(i.mu);
  for (;;) {
    std::vector<std::shared_ptr<SessionBase>> live;
    for (const auto& entry : i.sessions) {
      if (std::shared_ptr<SessionBase> s = entry.second.lock()) live.push_back(std::move(s));
    }
    lock.unlock();
    for (const auto& s : live) s->Stop();
    live.clear();
    lock.lock();
    if (i.cv.wait_for(lock, std::chrono::milliseconds(100), [&i] { return i.sessions.empty(); })) {
      break;
    }
  }
  lock.unlock();
  i.work.reset();
  i.ioc.stop();
  for (std::thread& t : i.threads) {
    if (t.joinable()) t.join();
  }
  beast::error_code ec;
  i.acceptor.close(ec);
  i.workers->Stop();
  i.stopped = true;
}

}  // namespace hh::rest
