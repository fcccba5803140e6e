#include "server/transport/daemon/grpc_services.h"

#include <deque>
#include <string>

#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "grpcpp/impl/codegen/server_callback_handlers.h"
#include "grpcpp/impl/rpc_method.h"
#include "grpcpp/impl/service_type.h"
#include "grpcpp/support/proto_buffer_reader.h"
#include "grpcpp/support/server_callback.h"
#include "hitchhike/v1/forecast.pb.h"
#include "hitchhike/v1/map.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/operations.pb.h"
#include "hitchhike/v1/planning.pb.h"
#include "hitchhike/v1/session.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "hitchhike/v1/zone.pb.h"
#include "server/serving/errors.h"

namespace hh::daemon {

namespace pb = google::protobuf;

grpc::Status ToGrpcStatus(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), std::string(s.message()),
                      ToRpcStatus(s).SerializeAsString());
}

namespace {

using Ptr = const std::atomic<serving::Pipeline*>*;

// The one `authorization` value of a call: "" when absent, UNAUTHENTICATED when sent twice
// (which one would win is not something a client should have to guess).
absl::StatusOr<std::string_view> Authorization(const grpc::CallbackServerContext& ctx) {
  const auto range = ctx.client_metadata().equal_range("authorization");
  std::string_view auth;
  int n = 0;
  for (auto it = range.first; it != range.second; ++it, ++n) {
    auth = std::string_view(it->second.data(), it->second.size());
  }
  if (n > 1) {
    return WithErrorInfo(
        absl::UnauthenticatedError(absl::StrCat(
            "the call carries ", n, " authorization metadata entries; send exactly one")),
        "DUPLICATE_AUTHORIZATION");
  }
  return auth;
}

absl::Status RunMethod(Ptr p, grpc::CallbackServerContext* ctx, const std::string& method,
                       const pb::Descriptor* in, const pb::Descriptor* out,
                       const grpc::ByteBuffer* request, grpc::ByteBuffer* response) {
  serving::Pipeline* pipeline = p->load(std::memory_order_acquire);
  if (pipeline == nullptr) {
    return absl::UnavailableError("the server is loading its snapshots; retry shortly");
  }
  auto auth = Authorization(*ctx);
  if (!auth.ok()) return auth.status();
  pb::MessageFactory* factory = pb::MessageFactory::generated_factory();
  const pb::Message* in_proto = factory->GetPrototype(in);
  const pb::Message* out_proto = factory->GetPrototype(out);
  if (in_proto == nullptr || out_proto == nullptr) {
    return absl::InternalError("no generated message for " + method);
  }
  std::unique_ptr<pb::Message> req(in_proto->New());
  std::unique_ptr<pb::Message> resp(out_proto->New());
  grpc::ByteBuffer copy(*request);  // shares the slices
  grpc::ProtoBufferReader reader(&copy);
  if (!req->ParseFromZeroCopyStream(&reader)) {
    return WithErrorInfo(
        absl::InvalidArgumentError(absl::StrCat("request is not a valid ", in->full_name())),
        "INVALID_REQUEST_MESSAGE", {{"type", in->full_name()}});
  }
  absl::Status s = pipeline->Call(serving::Transport::kGrpc, method, *auth, *req, resp.get());
  if (!s.ok()) return s;
  std::string bytes;
  if (!resp->SerializeToString(&bytes)) return absl::InternalError("response did not serialize");
  grpc::Slice slice(std::move(bytes));
  *response = grpc::ByteBuffer(&slice, 1);
  return absl::OkStatus();
}

// The answer to a call the worker pool did not queue (nothing parsed, no work done).
absl::Status Refused(rest::WorkerPool::Submit why) {
  if (why == rest::WorkerPool::Submit::kKeyFull) {
    return WithRetryAfter(
        WithErrorInfo(absl::ResourceExhaustedError(
                          "this key already has too many calls queued; retry after 1 s"),
                      "TOO_MANY_CALLS_IN_FLIGHT"),
        1);
  }
  return WithRetryAfter(
      WithErrorInfo(absl::UnavailableError("every gRPC worker is busy; retry after 1 s"),
                    "SERVER_BUSY"),
      1);
}

// A call answered before it reached Pipeline::Call still counts in hh_requests_total.
void CountRefused(Ptr p, const std::string& method, const absl::Status& status) {
  if (serving::Pipeline* pipeline = p->load(std::memory_order_acquire)) {
    pipeline->CountRefused(serving::Transport::kGrpc, method, status.code());
  }
}

// Every unary method of one hitchhike.v1 service, registered as a raw callback method (the
// service name and methods stay visible to reflection). Raw, so that a request that does not
// parse is answered INVALID_ARGUMENT by us rather than UNIMPLEMENTED by gRPC's typed handler.
class RawService final : public grpc::Service {
 public:
  RawService(Ptr p, rest::WorkerPool* pool, auth::RateLimiter* inline_slots,
             const pb::ServiceDescriptor* service) {
    for (int i = 0; i < service->method_count(); ++i) {
      const pb::MethodDescriptor* m = service->method(i);
      names_.push_back(absl::StrCat("/", service->full_name(), "/", m->name()));
      const std::string* name = &names_.back();
      const pb::Descriptor* in = m->input_type();
      const pb::Descriptor* out = m->output_type();
      AddMethod(new grpc::internal::RpcServiceMethod(
          name->c_str(), grpc::internal::RpcMethod::NORMAL_RPC, nullptr));
      MarkMethodRawCallback(
          i, new grpc::internal::CallbackUnaryHandler<grpc::ByteBuffer, grpc::ByteBuffer>(
                 [p, pool, inline_slots, name, in, out](grpc::CallbackServerContext* ctx,
                                                        const grpc::ByteBuffer* request,
                                                        grpc::ByteBuffer* response) {
                   auto* reactor = ctx->DefaultReactor();
                   auto auth = Authorization(*ctx);
                   if (!auth.ok()) {
                     CountRefused(p, *name, auth.status());
                     reactor->Finish(ToGrpcStatus(auth.status()));
                     return reactor;
                   }
                   auto run = [p, ctx, name, in, out, request, response, reactor] {
                     reactor->Finish(
                         ToGrpcStatus(RunMethod(p, ctx, *name, in, out, request, response)));
                   };
                   if (pool == nullptr) {
                     run();
                     return reactor;
                   }
                   // A key's first few calls at once run here, on gRPC's thread (no hand-off:
                   // a light client pays no extra thread wake-up). The rest go off gRPC's
                   // threads, queued under the caller's key: a flooding key's calls wait in
                   // their own lane (fair_queue.h) and cannot hold gRPC's threads.
                   if (inline_slots != nullptr && inline_slots->TryEnter(*auth)) {
                     const std::string key(*auth);
                     run();
                     inline_slots->Leave(key);
                     return reactor;
                   }
                   const rest::WorkerPool::Submit queued = pool->TrySubmit(*auth, std::move(run));
                   if (queued != rest::WorkerPool::Submit::kQueued) {
                     const absl::Status refused = Refused(queued);
                     CountRefused(p, *name, refused);
                     reactor->Finish(ToGrpcStatus(refused));
                   }
                   return reactor;
                 }));
    }
  }

 private:
  std::deque<std::string> names_;  // RpcServiceMethod keeps a const char* into each
};

}  // namespace

GrpcServices::GrpcServices(Ptr p, rest::WorkerPool* pool, int inline_per_key) {
  if (pool != nullptr && inline_per_key > 0) {
    inline_slots_ = std::make_unique<auth::RateLimiter>(
        auth::RateLimiterConfig{.max_in_flight = inline_per_key});
  }
  namespace v1 = hitchhike::v1;
  // Each service of every hitchhike.v1 file, found through a message of that file (which also
  // makes sure the file's descriptor is linked in).
  for (const pb::FileDescriptor* f :
       {v1::Forecast::descriptor()->file(), v1::Mission::descriptor()->file(),
        v1::Vessel::descriptor()->file(), v1::HeadingAnswer::descriptor()->file(),
        v1::Operation::descriptor()->file(), v1::Zone::descriptor()->file(),
        v1::LandOutline::descriptor()->file(), v1::CallerInfo::descriptor()->file()}) {
    for (int i = 0; i < f->service_count(); ++i) {
      services_.push_back(
          std::make_unique<RawService>(p, pool, inline_slots_.get(), f->service(i)));
    }
  }
}

GrpcServices::~GrpcServices() = default;

void GrpcServices::RegisterOn(grpc::ServerBuilder& builder) {
  for (auto& s : services_) builder.RegisterService(s.get());
}

}  // namespace hh::daemon
