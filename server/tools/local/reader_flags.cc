#include "server/tools/local/reader_flags.h"

#include <CLI/CLI.hpp>

#include "server/ingest/reader_options.h"

namespace hh::cli {

void AddReaderFlags(CLI::App* app, ReaderFlags* f, const std::string& scope, bool ingest) {
  for (const ingest::ReaderOptionSpec& spec : ingest::ReaderOptionSpecs()) {
    if (spec.ingest_only && !ingest) continue;
    const std::string flag = std::string("--") + spec.name;
    // The two variable names keep their help text without the scope (as before).
    const std::string help =
        (flag == "--u-var" || flag == "--v-var") ? spec.help : scope + spec.help;
    if (spec.takes_value) {
      app->add_option(flag, f->values[spec.name], help);
    } else {
      app->add_flag(flag, f->flags[spec.name], help);
    }
  }
}

absl::StatusOr<ReadOptions> ToReadOptions(const ReaderFlags& f) {
  ingest::ReaderOptionValues given;
  for (const auto& [name, value] : f.values) {
    if (!value.empty()) given.emplace_back(name, value);
  }
  for (const auto& [name, on] : f.flags) {
    if (on) given.emplace_back(name, "true");
  }
  ReadOptions o;
  if (absl::Status s = ingest::ApplyReaderOptions(given, {}, &o); !s.ok()) return s;
  return o;
}

}  // namespace hh::cli
