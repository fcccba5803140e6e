#include "server/transport/rest/http_server.h"

#include <httplib.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "server/serving/errors.h"

namespace hh::rest {
namespace {

void SplitSeconds(double s, time_t* sec, time_t* usec) {
  if (!(s > 0)) s = 0;
  double whole = std::floor(s);
  *sec = static_cast<time_t>(whole);
  *usec = static_cast<time_t>((s - whole) * 1e6);
}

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

// Exposes httplib's listening socket so that Start can raise its accept backlog: the library was
// built with CPPHTTPLIB_LISTEN_BACKLOG 5, and a burst of more connections than that loses SYNs,
// which clients only retry after a second.
template <class Base>
class ExposedServer : public Base {
 public:
  using Base::Base;
  socket_t listening_socket() const { return this->svr_sock_; }
};

void WriteResponse(const RestResponse& out, httplib::Response& res) {
  res.status = out.status;
  for (const auto& [name, value] : out.headers) res.set_header(name, value);
  res.set_content(out.body, out.content_type);
}

}  // namespace

HttpServer::HttpServer(HttpServerOptions options, const Router* router)
    : options_(std::move(options)), router_(router) {}

HttpServer::~HttpServer() { Shutdown(); }

void HttpServer::AddRawHandler(std::string method, std::string exact_path, RawHandler handler) {
  raw_handlers_[absl::StrCat(method, " ", exact_path)] = std::move(handler);
}

void HttpServer::SetObserver(RequestObserver observer) { observer_ = std::move(observer); }

RestResponse HttpServer::HandleForTest(const RestRequest& request, std::string* route) const {
  return Dispatch(request, route);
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
      return raw->second(request);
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

absl::Status HttpServer::Start() {
  if (server_ != nullptr) return absl::FailedPreconditionError("HttpServer already started");
  if (options_.worker_threads < 1) return absl::InvalidArgumentError("worker_threads < 1");
  if (options_.port < 0 || options_.port > 65535) return absl::InvalidArgumentError("bad port");
  if (options_.tls_cert_path.empty() != options_.tls_key_path.empty()) {
    return absl::InvalidArgumentError("TLS needs both a certificate and a key");
  }
  std::function<socket_t()> listening_socket;
  if (!options_.tls_cert_path.empty()) {
#ifdef CPPHTTPLIB_OPENSSL_SUPPORT
    auto tls = std::make_unique<ExposedServer<httplib::SSLServer>>(options_.tls_cert_path.c_str(),
                                                                   options_.tls_key_path.c_str());
    listening_socket = [s = tls.get()] { return s->listening_socket(); };
    server_ = std::move(tls);
#else
    return absl::InvalidArgumentError("httplib was built without TLS support");
#endif
  } else {
    auto plain = std::make_unique<ExposedServer<httplib::Server>>();
    listening_socket = [s = plain.get()] { return s->listening_socket(); };
    server_ = std::move(plain);
  }
  if (!server_->is_valid()) {
    server_.reset();
    return absl::InvalidArgumentError("cannot load the TLS certificate or key");
  }
  httplib::Server& svr = *server_;
  const int threads = options_.worker_threads;
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  svr.set_payload_max_length(options_.max_request_body_bytes);
  time_t sec, usec;
  SplitSeconds(options_.read_timeout_s, &sec, &usec);
  svr.set_read_timeout(sec, usec);
  SplitSeconds(options_.write_timeout_s, &sec, &usec);
  svr.set_write_timeout(sec, usec);
  svr.set_keep_alive_max_count(options_.keep_alive ? std::max(1, options_.keep_alive_max_count)
                                                   : 1);
  svr.set_keep_alive_timeout(std::max(0, options_.keep_alive_timeout_s));
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle plus delayed ACKs add
  // ~40 ms to every response.
  svr.set_tcp_nodelay(true);
  // httplib's default also sets SO_REUSEPORT, which lets a second server bind the same port and
  // silently share its traffic; we want "address in use" instead.
  svr.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof(yes));
  });

  auto handle = [this](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string route = "unmatched";
    RestResponse out;
    try {
      RestRequest r;
      r.method = req.method == "HEAD" ? "GET" : req.method;
      const std::string& target = req.target;
      size_t q = target.find('?');
      r.path = target.substr(0, q);
      absl::StatusOr<std::vector<std::pair<std::string, std::string>>> query =
          ParseQueryString(q == std::string::npos ? "" : absl::string_view(target).substr(q + 1));
      r.body = req.body;
      for (const auto& [name, value] : req.headers) {
        r.headers.emplace_back(absl::AsciiStrToLower(name), value);
      }
      r.peer = absl::StrCat(req.remote_addr, ":", req.remote_port);
      if (!query.ok()) {
        out = ErrorResponse(WithErrorInfo(query.status(), "INVALID_QUERY_PARAMETER"));
      } else {
        r.query = *std::move(query);
        out = Dispatch(r, &route);
      }
    } catch (const std::exception& e) {
      out = Internal(absl::StrCat("internal error: ", e.what()));
    } catch (...) {
      out = Internal("internal error");
    }
    if (out.status >= 400 && out.body.empty()) {
      // A raw handler's bare error: same AIP-193 shape as everything else.
      RestResponse filled = ErrorResponse(
          WithErrorInfo(StatusForHttp(out.status), ReasonForHttp(out.status)), out.status);
      out.body = std::move(filled.body);
      out.content_type = filled.content_type;
    }
    WriteResponse(out, res);
    if (observer_) {
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      try {
        observer_(route, out.status, dt);
      } catch (...) {
      }
    }
  };
  // [\s\S]* rather than .*: a decoded path may contain line breaks.
  const std::string any = R"([\s\S]*)";
  svr.Get(any, handle);
  svr.Post(any, handle);
  svr.Put(any, handle);
  svr.Patch(any, handle);
  svr.Delete(any, handle);
  svr.Options(any, handle);
  // Responses httplib makes itself (no body yet): give them an AIP-193 body too.
  svr.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request&,
                                                                    httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    WriteResponse(ErrorResponse(WithErrorInfo(StatusForHttp(res.status), ReasonForHttp(res.status)),
                                res.status),
                  res);
    if (observer_) {
      try {
        observer_("unmatched", res.status, 0.0);
      } catch (...) {
      }
    }
    return httplib::Server::HandlerResponse::Handled;
  }));
  svr.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        WriteResponse(Internal("internal error"), res);
      });

  if (options_.port == 0) {
    port_ = svr.bind_to_any_port(options_.host);
  } else {
    port_ = svr.bind_to_port(options_.host, options_.port) ? options_.port : -1;
  }
  if (port_ < 0) {
    server_.reset();
    return absl::UnavailableError(absl::StrCat("cannot bind ", options_.host, ":", options_.port));
  }
  if (options_.listen_backlog > 0) ::listen(listening_socket(), options_.listen_backlog);
  listen_returned_ = false;
  thread_ = std::thread([this] {
    server_->listen_after_bind();
    listen_returned_ = true;
  });
  // stop() is a no-op until the accept loop runs, so wait for it: Shutdown right after Start must
  // not hang.
  while (!server_->is_running() && !listen_returned_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!server_->is_running()) {
    thread_.join();
    server_.reset();
    return absl::UnavailableError("the HTTP accept loop did not start");
  }
  return absl::OkStatus();
}

void HttpServer::Shutdown() {
  if (server_ != nullptr) server_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace hh::rest
