// The gRPC face of the API: one raw callback-API service per hitchhike.v1 service, each method
// a thin adapter onto Pipeline::Call (so gRPC and REST share auth, limits, metrics and logic).
//
// Contract: the `authorization` metadata carries "Bearer <key>" (two or more entries:
// UNAUTHENTICATED, reason DUPLICATE_AUTHORIZATION); errors become grpc::Status with the same
// code and message and a google.rpc.Status (with ErrorInfo / RetryInfo) in the binary error
// details. Until the backend is ready every call fails with UNAVAILABLE. The methods are
// registered raw, from the hitchhike.v1 service descriptors (so every RPC of the protos is
// served, and reflection lists the services): request bytes that do not parse as the method's
// request type give INVALID_ARGUMENT "request is not a valid <type>".
// Scheduling: with a WorkerPool, up to inline_per_key calls of one `authorization` value at once
// run inline on gRPC's callback thread (a light client pays no hand-off); every further call of
// that key runs on the pool, queued under the key and served round-robin over the keys
// (rest/worker_pool.h), so a flooding key cannot hold gRPC's threads; a call
// the pool refuses is answered at once, before its request is parsed: RESOURCE_EXHAUSTED
// (ErrorInfo TOO_MANY_CALLS_IN_FLIGHT, RetryInfo 1 s) when its key has too many calls queued,
// UNAVAILABLE (SERVER_BUSY, RetryInfo 1 s) when the pool's whole queue is full or it is stopping.
// Refused calls (these, and a duplicate authorization) count in hh_requests_total with their
// code (Pipeline::CountRefused) once the pipeline is ready.
// Without a pool (null) calls run inline on gRPC's callback threads. The pool must outlive the
// grpc::Server (stop it after Server::Wait).
#ifndef HITCHHIKE_SERVER_TRANSPORT_DAEMON_GRPC_SERVICES_H_
#define HITCHHIKE_SERVER_TRANSPORT_DAEMON_GRPC_SERVICES_H_

#include <atomic>
#include <memory>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "server/serving/auth/rate_limit.h"
#include "server/serving/pipeline.h"
#include "server/transport/rest/worker_pool.h"

namespace hh::daemon {

// Registers every service on `builder`; `pipeline` may be null until the backend is ready;
// `pool` may be null (calls run inline).
class GrpcServices {
 public:
  GrpcServices(const std::atomic<serving::Pipeline*>* pipeline, rest::WorkerPool* pool,
               int inline_per_key = 0);
  ~GrpcServices();
  void RegisterOn(grpc::ServerBuilder& builder);

 private:
  std::unique_ptr<auth::RateLimiter> inline_slots_;  // Per-key inline calls (null: none).
  std::vector<std::unique_ptr<grpc::Service>> services_;
};

grpc::Status ToGrpcStatus(const absl::Status& s);

}  // namespace hh::daemon

#endif  // HITCHHIKE_SERVER_TRANSPORT_DAEMON_GRPC_SERVICES_H_
