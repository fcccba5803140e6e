#include "server/sim/eval/pool.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "google/protobuf/util/json_util.h"
#include "server/sim/eval/navigation.h"
#include "server/sim/eval/report.h"

namespace hh::eval {
namespace {

absl::StatusOr<evalpb::Results> ReadResults(const std::string& dir) {
  const std::string path = dir + "/results.json";
  std::ifstream f(path, std::ios::binary);
  if (!f) return absl::NotFoundError(absl::StrCat("no results.json in ", dir, " (run finished?)"));
  std::stringstream text;
  text << f.rdbuf();
  evalpb::Results r;
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = true;  // a run written by a newer build
  if (!google::protobuf::util::JsonStringToMessage(text.str(), &r, opts).ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, " is not a navigation results file"));
  }
  return r;
}

std::vector<std::string> Controllers(const evalpb::Results& r) {
  return {r.options().controllers().begin(), r.options().controllers().end()};
}

}  // namespace

absl::StatusOr<evalpb::PooledResults> PoolRuns(const std::vector<std::string>& dirs) {
  if (dirs.empty()) return absl::InvalidArgumentError("no runs to pool");
  evalpb::PooledResults out;
  std::vector<evalpb::MissionRecord> all;
  std::vector<std::string> controllers;
  double rmse_sum = 0, wall_s = 0;
  int skipped = 0;
  for (const std::string& dir : dirs) {
    absl::StatusOr<evalpb::Results> r = ReadResults(dir);
    if (!r.ok()) return r.status();
    if (!r->options().kind().empty()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s is an eval %s run: eval pool pools eval navigation runs only", dir,
                          r->options().kind()));
    }
    if (out.runs_size() == 0) {
      controllers = Controllers(*r);
    } else if (Controllers(*r) != controllers) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s ran controllers %s, %s ran %s: pool runs of the same controllers", dirs.front(),
          absl::StrJoin(controllers, ","), dir, absl::StrJoin(Controllers(*r), ",")));
    }
    auto journal = ReadJournal(dir + "/journal.jsonl", r->options().missions());
    if (!journal.ok()) return journal.status();
    std::vector<evalpb::MissionRecord> records;
    for (auto& [i, rec] : *journal) {
      if (rec.infeasible()) continue;
      rmse_sum += rec.forecast_rmse_mps();
      records.push_back(rec);
      all.push_back(std::move(rec));
    }
    if (static_cast<int>(records.size()) != r->missions()) {
      return absl::DataLossError(
          absl::StrFormat("%s: results.json counts %d missions, its journal %d", dir, r->missions(),
                          records.size()));
    }
    // The run's own figures, from the same records and code as the pooled ones.
    if (absl::Status s = SetRecordStatistics(records, controllers, &*r); !s.ok()) return s;
    skipped += r->skipped_infeasible();
    wall_s += r->wall_s();
    out.add_runs(dir);
    *out.add_per_run() = *std::move(r);
  }
  evalpb::Results& p = *out.mutable_pooled();
  *p.mutable_options() = out.per_run(0).options();
  p.set_missions(static_cast<int>(all.size()));
  p.set_skipped_infeasible(skipped);
  p.set_wall_s(wall_s);
  p.set_mean_forecast_rmse_mps(all.empty() ? std::nan("") : rmse_sum / all.size());
  if (absl::Status s = SetRecordStatistics(all, controllers, &p); !s.ok()) return s;
  return out;
}

std::string PoolMarkdown(const evalpb::PooledResults& pr) {
  const evalpb::Results& p = pr.pooled();
  std::string out;
  for (int k = 0; k < pr.runs_size(); ++k) {
    const evalpb::Results& r = pr.per_run(k);
    absl::StrAppend(&out,
                    absl::StrFormat("- run %d: `%s`, truth `%s`, forecast `%s`, %d missions, "
                                    "mean forecast RMSE %.3f m/s\n",
                                    k + 1, pr.runs(k), r.options().truth(), r.options().forecast(),
                                    r.missions(), r.mean_forecast_rmse_mps()));
  }
  std::string head = "\n| Controller |", rule = "|---|";
  for (int k = 0; k < pr.runs_size(); ++k) {
    absl::StrAppend(&head, " run ", k + 1, " |");
    absl::StrAppend(&rule, "---|");
  }
  absl::StrAppend(&out, head, " pooled | 95 % interval | rho median (p90), n | p vs naive |\n",
                  rule, "---|---|---|---|\n");
  for (int c = 0; c < p.controllers_size(); ++c) {
    const evalpb::ControllerSummary& s = p.controllers(c);
    std::string row = absl::StrCat("| ", s.controller(), " |");
    for (const evalpb::Results& r : pr.per_run()) {
      const bool has = c < r.controllers_size() && r.controllers(c).controller() == s.controller();
      absl::StrAppend(&row, " ", has ? Pct(r.controllers(c).success_rate()) : "–", " |");
    }
    const std::string rho = s.rho_count() > 0 ? absl::StrFormat("%.3f (%.3f), %d", s.rho_median(),
                                                                s.rho_p90(), s.rho_count())
                                              : "–";
    absl::StrAppend(&out, row, " ", Pct(s.success_rate()), " |", " ", SuccessInterval(s), " | ",
                    rho, " | ", PValue(s.p_value_vs_naive()), " |\n");
  }
  auto consistency = [](const evalpb::HindsightConsistency& h) {
    return absl::StrFormat("median %.3f, p90 %.3f (max %.3f); naive more than 2 %% faster in %s",
                           h.ttr_over_arrival_median(), h.ttr_over_arrival_p90(),
                           h.ttr_over_arrival_max(), Pct(h.naive_faster_fraction()));
  };
  absl::StrAppend(&out, "\nBest in hindsight, TTR / arrival:\n");
  for (int k = 0; k < pr.runs_size(); ++k) {
    absl::StrAppend(&out, "- run ", k + 1, ": ", consistency(pr.per_run(k).hindsight_consistency()),
                    "\n");
  }
  absl::StrAppend(&out, "- pooled (", p.missions(),
                  " missions): ", consistency(p.hindsight_consistency()), "\n");
  const evalpb::LeadDistribution& l = p.leads();
  if (l.missions() > 0) {
    absl::StrAppend(&out, absl::StrFormat("\nLeads, pooled: median %.1f h, p10 %.1f, p90 %.1f.\n",
                                          l.median_hours(), l.p10_hours(), l.p90_hours()));
  }
  return out;
}

}  // namespace hh::eval
