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
#ifndef HITCHHIKE_SERVER_TRANSPORT_DAEMON_GRPC_SERVICES_H_
#define HITCHHIKE_SERVER_TRANSPORT_DAEMON_GRPC_SERVICES_H_

#include <atomic>
#include <memory>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "server/serving/pipeline.h"

namespace hh::daemon {

// Registers every service on `builder`; `pipeline` may be null until the backend is ready.
class GrpcServices {
 public:
  explicit GrpcServices(const std::atomic<serving::Pipeline*>* pipeline);
  ~GrpcServices();
  void RegisterOn(grpc::ServerBuilder& builder);

 private:
  std::vector<std::unique_ptr<grpc::Service>> services_;
};

grpc::Status ToGrpcStatus(const absl::Status& s);

}  // namespace hh::daemon

#endif  // HITCHHIKE_SERVER_TRANSPORT_DAEMON_GRPC_SERVICES_H_
