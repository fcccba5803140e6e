// table.md of a stranding benchmark (`hitchhike eval safety`, safety.h): the setting, a table of
// stranding (with its 95 % Wilson interval), success, rho and the one-sided z-tests against the
// baseline per controller (the layout of the seed's Table 7.1), and the stranding-risk query's
// reliability in 5 bins (count, mean predicted p, observed frequency with its Wilson interval)
// and per controller (mean predicted, observed, Brier score). report.h's MarkdownTable returns
// it for a Results whose options.kind is "safety"; the other report files are report.h's.
#ifndef HITCHHIKE_SERVER_SIM_EVAL_SAFETY_REPORT_H_
#define HITCHHIKE_SERVER_SIM_EVAL_SAFETY_REPORT_H_

#include <string>

#include "hitchhike/eval/v1/navigation.pb.h"

namespace hh::eval {

std::string SafetyMarkdownTable(const ::hitchhike::eval::v1::Results& results);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_SAFETY_REPORT_H_
