// Truth and forecast sources for `hitchhike eval navigation`.
//
// SRC grammar (ParseSourceSpec):
// - "persistence": a forecast only, the truth's field at issue time held constant.
// - "DIR" where DIR/manifest.json exists: a synthetic-ocean directory (`hitchhike synth ocean`:
//   truth/ daily files, forecasts/YYYYMMDD/ cycles, manifest.json listing both).
// - "DIR" or "DIR:SOURCE" where DIR/catalog.sqlite exists: a data directory; SOURCE is the
//   catalogue's source name (e.g. "hycom"), required when the catalogue holds more than one.
//   Parsing opens the catalogue (briefly: it takes the data directory's writer lock, so it fails
//   with FailedPrecondition while a server runs on DIR) to resolve the source.
//
// Contract:
// - LoadTruth returns a field covering at least [t0, t1] (OutOfRange if the source does not); a
//   catalogue source of one cycle with one time step (a daily mean) is a steady truth.
//   kSynthDir: the manifest's truth files merged in time order (only the days needed).
//   kCatalog: a hindcast assembled from the source's catalogued cycles (sorted by issue; for an
//   issue time catalogued twice, the one ingested last): cycle i gives its slices in
//   [issue_i, issue_{i+1}), the last cycle all its slices from its issue on, i.e. the best
//   analysis available at each time. Only the slices from the last one at or before t0 to the
//   first one at or after t1 are kept. All cycles used must share one grid (FailedPrecondition
//   otherwise); a node that is land in any of them is land in the hindcast.
//   kPersistence: InvalidArgument.
// - OpenForecastSource: CycleIssuedAt(t) returns the newest cycle issued at or before t (1 us
//   tolerance), never a later one; NotFound when none is. The cycle's issue_unix_s is its own
//   issue time (it may be earlier than the asked one) and its id is stable (kCatalog: the
//   forecast id; kSynthDir: "synth-<issue RFC 3339>"; kPersistence: as sim::PersistenceSource).
//   kSynthDir and kCatalog cycles keep their own horizon (horizon_s is used by persistence
//   only). Thread-safe: each cycle is loaded once (concurrent callers of the same cycle wait for
//   the one load; different cycles load in parallel) and shared as shared_ptr<const FlowField>;
//   a failed load is remembered and returned again. NetCDF reads (kSynthDir) are serialised
//   by a process-wide lock here, as NetCDF-C is not thread-safe.
// - Catalogue blobs are read by path after the catalogue is closed again: the lock is not held
//   while simulating. A blob deleted in the meantime (retention) fails its cycle's load.
#ifndef HITCHHIKE_SERVER_SIM_EVAL_SOURCES_H_
#define HITCHHIKE_SERVER_SIM_EVAL_SOURCES_H_

#include <memory>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/simulator.h"

namespace hh::eval {

struct SourceSpec {
  enum class Kind { kPersistence, kSynthDir, kCatalog };
  Kind kind = Kind::kPersistence;
  std::string dir;     // as given (kSynthDir, kCatalog)
  std::string source;  // kCatalog: the catalogue source, resolved when there is only one
  std::string text;    // the SRC text, for messages
};

// InvalidArgument for an empty text or a bad SOURCE name (or a SOURCE after a synthetic-ocean
// directory); NotFound for a missing directory, a directory with neither manifest.json nor
// catalog.sqlite, an empty catalogue or a SOURCE the catalogue lacks; InvalidArgument listing
// the sources when the catalogue holds several and none is named.
absl::StatusOr<SourceSpec> ParseSourceSpec(std::string_view text);

absl::StatusOr<std::shared_ptr<const FlowField>> LoadTruth(const SourceSpec& spec, double t0_unix_s,
                                                           double t1_unix_s);

// `truth` is needed for kPersistence only (InvalidArgument if null there).
absl::StatusOr<std::unique_ptr<sim::ForecastSource>> OpenForecastSource(
    const SourceSpec& spec, std::shared_ptr<const FlowField> truth, double horizon_s);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_SOURCES_H_
