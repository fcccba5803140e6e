// hitchhiked: the Hitchhike planning server (gRPC + REST from one proto, scheduled solves,
// hot-swapped snapshots). Flags are a contract (docs/api.md, docs/operations.md); every flag
// can also come from --config FILE (TOML/INI, keys = long flag names).
#include <signal.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "server/planning/hj/solver_presets.h"
#include "server/transport/daemon/log.h"
#include "server/transport/daemon/server.h"

int main(int argc, char** argv) {
  hh::daemon::DaemonOptions o;
  CLI::App app{"hitchhiked: planning server for underactuated vessels riding ocean currents"};
  app.set_config("--config", "", "read flags from this TOML/INI file");
  app.add_option("--data-dir", o.backend.data_dir, "data directory (catalog, values, keys)")
      ->required();
  app.add_option("--grpc-listen", o.grpc_listen, "gRPC address HOST:PORT (port 0 = any)");
  app.add_option("--http-listen", o.http_listen, "REST address HOST:PORT (port 0 = any)");
  app.add_option("--http-threads", o.http_threads,
                 "REST handler worker threads (connections need none)");
  app.add_option("--http-io-threads", o.http_io_threads, "REST event-loop threads");
  app.add_option("--http-max-queued", o.http_max_queued,
                 "REST requests waiting for a worker before 503");
  app.add_option("--http-header-timeout-s", o.http_header_timeout_s,
                 "deadline for a whole request header");
  app.add_option("--http-body-timeout-s", o.http_body_timeout_s,
                 "deadline for a whole request body");
  app.add_option("--http-write-timeout-s", o.http_write_timeout_s, "deadline for a whole response");
  app.add_option("--http-keep-alive-timeout-s", o.http_keep_alive_timeout_s,
                 "idle time before a kept-alive connection is closed");
  app.add_option("--http-keep-alive-max-requests", o.http_keep_alive_max_requests,
                 "requests per REST connection (1 = no keep-alive)");
  app.add_option("--http-max-connections", o.http_max_connections,
                 "open REST connections in total (0 = no limit)");
  app.add_option("--http-max-connections-per-ip", o.http_max_connections_per_ip,
                 "open REST connections per client address (0 = no limit)");
  app.add_option("--http-max-connections-per-key", o.http_max_connections_per_key,
                 "open REST connections per Authorization value (0 = no limit)");
  app.add_option("--http-max-in-flight-per-key", o.http_max_in_flight_per_key,
                 "REST requests in flight per Authorization value (or per client address "
                 "without one); the key's further connections wait unread (0 = no limit)");
  app.add_option("--grpc-threads", o.grpc_threads, "gRPC handler worker threads");
  app.add_option("--grpc-max-queued", o.grpc_max_queued,
                 "gRPC calls waiting for a worker before UNAVAILABLE (0 = no limit)");
  app.add_option("--grpc-max-queued-per-key", o.grpc_max_queued_per_key,
                 "gRPC calls of one key waiting for a worker before RESOURCE_EXHAUSTED (0 = none)");
  app.add_option("--grpc-inline-per-key", o.grpc_inline_per_key,
                 "gRPC calls of one key at once run on gRPC's own thread (0 = none)");
  app.add_option("--max-workers-per-key", o.max_workers_per_key,
                 "workers of each pool (REST, gRPC) one key may occupy (-1 = 3/4, 0 = all)");
  app.add_option("--solve-workers", o.backend.solve_workers, "solves run at once");
  app.add_option("--solve-threads", o.backend.solver.threads, "threads per solve");
  app.add_option("--solve-nice", o.backend.solve_nice, "CPU nice value of solve threads");
  std::string scheme, time_scheme;
  app.add_option("--scheme", scheme, "first|eno2|weno3|weno5 (default weno3)");
  app.add_option("--time-scheme", time_scheme, "rk1|rk2|rk3 (default rk3)");
  app.add_option("--output-interval-minutes", o.backend.solver.output_interval_s,
                 "spacing of stored value slices")
      ->transform([](std::string s) { return std::to_string(std::stod(s) * 60); });
  app.add_option("--obstacles-min-depth-m", o.backend.obstacles_min_depth_m,
                 "default depth threshold of missions without min_depth_m (needs an imported "
                 "bathymetry; <0: the imported setting, or land only without a bathymetry)");
  app.add_option("--steady-horizon-hours", o.backend.steady_horizon_s,
                 "horizon of solves on a forecast with one time step, held steady (default 120)")
      ->check(CLI::PositiveNumber)
      ->transform([](std::string s) { return std::to_string(std::stod(s) * 3600); });
  app.add_option("--keep-value-versions", o.backend.keep_value_versions,
                 "value-function versions kept per mission");
  app.add_option("--retention-cycles", o.backend.retention.max_cycles_per_source,
                 "forecast cycles kept per source (0 = all)");
  app.add_option("--retention-bytes", o.backend.retention.max_total_bytes,
                 "forecast blob budget in bytes (0 = none)");
  app.add_option("--daily-at", o.daily_at, "daily recompute time HH:MM UTC (empty = none)");
  app.add_option("--inbox-poll-s", o.inbox_poll_s, "seconds between DATA/inbox/ scans");
  app.add_option("--inbox-min-age-s", o.inbox_min_age_s,
                 "inbox entries modified less than this long ago are left for the next scan "
                 "(default 10)");
  app.add_option("--max-decoded-bytes", o.backend.max_decoded_bytes,
                 "most bytes one forecast file may decode to, checked on its declared sizes "
                 "before reading (0 = half the memory limit, <0 = none)");
  app.add_option("--ingest-deadline-s", o.backend.ingest_deadline_s,
                 "wall-clock limit of one ingest (import or inbox entry); 0 = none (default 600)");
  app.add_option("--stale-after-hours", o.limits.stale_after_s, "flag answers stale after this")
      ->transform([](std::string s) { return std::to_string(std::stod(s) * 3600); });
  app.add_option("--request-deadline-s", o.limits.request_deadline_s,
                 "server-side deadline of every request");
  app.add_option("--max-request-bytes", o.max_request_bytes, "largest request body/message");
  app.add_option("--max-import-bytes", o.limits.max_import_bytes, "largest uploaded forecast");
  app.add_option("--max-page-size", o.limits.max_page_size, "largest list page");
  app.add_option("--max-window-samples", o.limits.max_window_samples,
                 "most start times in a time-to-reach window");
  app.add_option("--max-schedule-steps", o.limits.max_schedule_steps,
                 "most steps in a heading schedule");
  app.add_option("--max-risk-members", o.limits.max_risk_members, "largest stranding-risk ensemble")
      ->check(CLI::Range(1, 4096));
  app.add_option("--risk-error-rmse-mps", o.limits.risk_error_rmse_mps,
                 "forecast-error RMSE of the stranding-risk ensembles")
      ->check(CLI::Range(0.0, 5.0));
  app.add_option("--max-risk-batch", o.limits.max_risk_batch,
                 "most vessels in one BatchGetStrandingRisk")
      ->check(CLI::Range(1, 10000));
  app.add_option("--risk-cache-entries", o.limits.risk_cache_entries,
                 "stranding-risk answers kept for repeated polls (0 = none)")
      ->check(CLI::Range(0, 1 << 20));
  app.add_option("--risk-map-members", o.backend.risk_map.members,
                 "members of the regional stranding-risk map computed after each solve (0 = no "
                 "maps; default 32)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--risk-map-spacing-deg", o.backend.risk_map.spacing_deg,
                 "cell spacing of the regional risk maps (default 0.25)")
      ->check(CLI::Range(0.01, 10.0));
  std::string risk_map_days = "3,5,10";
  app.add_option("--risk-map-horizons-days", risk_map_days,
                 "horizons of the regional risk maps, increasing (default 3,5,10)");
  app.add_option("--risk-map-dt-s", o.backend.risk_map.dt_s,
                 "RK4 step of the risk maps' drifts (default 3600)")
      ->check(CLI::Range(60.0, 3600.0));
  app.add_option("--risk-map-start-step-hours", o.backend.risk_map.start_step_s,
                 "spacing of the risk maps' drift start times (default 24)")
      ->check(CLI::Range(1.0, 240.0))
      ->transform([](std::string s) { return std::to_string(std::stod(s) * 3600); });
  app.add_option("--risk-map-span-hours", o.backend.risk_map.span_s,
                 "drift starts of a risk map from the value's start over this span (default 24)")
      ->check(CLI::Range(0.0, 960.0))
      ->transform([](std::string s) { return std::to_string(std::stod(s) * 3600); });
  app.add_option("--max-land-polygons", o.limits.max_land_polygons,
                 "most polygons in a land outline (GET .../missions/*:land)");
  app.add_option("--max-current-points", o.limits.max_current_points,
                 "most points in a strided current field (GET .../missions/*:currents)");
  app.add_option("--cors-origin", o.cors_origin,
                 "allow cross-origin REST calls from this origin (e.g. https://ops.example.org, or "
                 "*; empty = no CORS, the default)");
  app.add_flag("--no-dashboard", o.no_dashboard, "do not serve the dashboard page at /");
  app.add_option("--dashboard-tile-url", o.dashboard_tile_url,
                 "base-map tile URL template for the dashboard ({z}/{x}/{y}; empty = none, the "
                 "page draws land from the forecast)");
  app.add_option("--rate-query-per-s", o.rates.query.rate_per_s, "query rate per key (0 = none)");
  app.add_option("--rate-query-burst", o.rates.query.burst, "query burst per key");
  app.add_option("--rate-vessel-per-s", o.rates.vessel_poll.rate_per_s, "vessel-poll rate per key");
  app.add_option("--rate-vessel-burst", o.rates.vessel_poll.burst, "vessel-poll burst per key");
  app.add_option("--rate-admin-per-s", o.rates.admin.rate_per_s, "admin rate per key");
  app.add_option("--rate-admin-burst", o.rates.admin.burst, "admin burst per key");
  app.add_option("--max-in-flight-per-key", o.rates.max_in_flight,
                 "calls of one API key in flight at once, REST and gRPC together (0 = no limit; "
                 "more: RESOURCE_EXHAUSTED / 429)");
  app.add_option("--max-fix-future-s", o.limits.max_fix_future_s,
                 "refuse position fixes more than this many seconds ahead of the server's clock");
  app.add_option("--tls-cert", o.tls_cert, "PEM certificate (with --tls-key: TLS on both ports)");
  app.add_option("--tls-key", o.tls_key, "PEM private key");
  app.add_option("--whatif-workers", o.backend.whatif.workers, "what-if operations run at once");
  app.add_option("--whatif-max-queue", o.backend.whatif.max_queue,
                 "what-ifs waiting, all operators (more: RESOURCE_EXHAUSTED)");
  app.add_option("--whatif-per-tenant", o.backend.whatif.per_tenant,
                 "what-ifs queued or running per operator (more: RESOURCE_EXHAUSTED)");
  app.add_option("--whatif-nice", o.backend.whatif.nice, "CPU nice value of what-if threads");
  app.add_option("--whatif-sched-idle", o.backend.whatif.idle_class,
                 "what-if threads in the SCHED_IDLE class: CPU only when queries leave some "
                 "(default true)");
  app.add_option("--whatif-max-runs", o.backend.whatif_limits.max_runs,
                 "most runs (starts x ensemble members) in one what-if");
  app.add_option("--whatif-max-members", o.backend.whatif_limits.max_members,
                 "most ensemble members in one what-if");
  app.add_option("--whatif-max-t-max-hours", o.backend.whatif_limits.max_t_max_hours,
                 "largest t_max_hours of a what-if");
  std::string ports_file;
  app.add_option("--ports-file", ports_file,
                 "once serving, write \"GRPC_PORT HTTP_PORT\" here (for port 0)");
  app.add_option("--drain-timeout-s", o.drain_timeout_s, "SIGTERM: wait this long for requests");
  // Defaults a demanding operator expects: generous query rates, modest vessel polls.
  o.rates.query = {200, 400};
  o.rates.vessel_poll = {1, 20};
  o.rates.admin = {2, 10};
  o.rates.max_in_flight = 16;
  o.backend.ingest_deadline_s = 600;
  o.backend.whatif.nice = 15;  // below solves: a what-if never delays heading queries
  o.backend.risk_map.members = 32;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  // A bad scheme name stops the start, with the accepted names.
  absl::StatusOr<hh::SolverOptions> solver =
      hh::WithSchemeNames(o.backend.solver, scheme, time_scheme);
  if (!solver.ok()) {
    std::fprintf(stderr, "error: --%s\n", std::string(solver.status().message()).c_str());
    return 2;
  }
  o.backend.solver = *std::move(solver);
  o.backend.risk_map.horizons_s.clear();
  for (absl::string_view d : absl::StrSplit(risk_map_days, ',', absl::SkipWhitespace())) {
    double days = 0;
    if (!absl::SimpleAtod(d, &days) || !(days > 0) || days > 60 ||
        (!o.backend.risk_map.horizons_s.empty() &&
         !(days * 86400 > o.backend.risk_map.horizons_s.back()))) {
      std::fprintf(stderr,
                   "error: --risk-map-horizons-days must be increasing days in (0, 60], got %s\n",
                   risk_map_days.c_str());
      return 2;
    }
    o.backend.risk_map.horizons_s.push_back(days * 86400);
  }
  if (o.backend.risk_map.horizons_s.empty()) {
    std::fprintf(stderr, "error: --risk-map-horizons-days needs at least one horizon\n");
    return 2;
  }
  // The maps' error model is the ensembles'.
  o.backend.risk_map.error_rmse_mps = o.limits.risk_error_rmse_mps;
  if (o.tls_cert.empty() != o.tls_key.empty()) {
    std::fprintf(stderr, "error: --tls-cert and --tls-key go together\n");
    return 2;
  }
  // Every REST connection is a file descriptor and costs no thread: allow as many as the hard
  // limit permits (the soft limit is often 1024).
  if (rlimit rl{}; getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < rl.rlim_max) {
    rl.rlim_cur = rl.rlim_max;
    setrlimit(RLIMIT_NOFILE, &rl);
  }
  // Signals are taken by a waiting thread (sigwait), never in a handler.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);

  hh::daemon::Daemon daemon(o);
  if (absl::Status s = daemon.Start(); !s.ok()) {
    hh::daemon::Log("error", "cannot start", {{"error", std::string(s.message())}});
    std::fprintf(stderr, "error: %s\n", std::string(s.message()).c_str());
    return absl::IsInvalidArgument(s) ? 2 : 1;
  }
  if (!ports_file.empty()) {
    const std::string tmp = ports_file + ".tmp";
    if (FILE* f = std::fopen(tmp.c_str(), "w")) {
      std::fprintf(f, "%d %d\n", daemon.grpc_port(), daemon.http_port());
      std::fclose(f);
      std::rename(tmp.c_str(), ports_file.c_str());
    }
  }
  int sig = 0;
  sigwait(&set, &sig);
  hh::daemon::Log("info", "draining",
                  {{"signal", std::string(sig == SIGTERM ? "SIGTERM" : "SIGINT")}});
  daemon.Shutdown();
  return 0;
}
