// TimeMeanFlow: means of a FlowField over consecutive time windows, e.g. 30-day "monthly" means
// of a hindcast or of daily forecasts for the coarse growth solve (issue 15 §2).
//
// Contract: window k covers [t_first + k*window_s, t_first + (k+1)*window_s) clipped to the
// field's last time (the last window may be shorter; one shorter than a tenth of a window joins
// the previous one). Its mean is the exact time integral of the field, linear between slices,
// over the window divided by its length. Means are stamped at the windows' midpoints, except
// that the first is stamped at t_first and the last at t_last, so that the result covers the same
// span as the input (CoversTime) and is linear in time between the stamps. Land stays land. A
// steady (single-slice) field is returned unchanged. Fails on a non-positive window.
#ifndef HITCHHIKE_SERVER_PLANNING_FLOW_TIME_MEAN_H_
#define HITCHHIKE_SERVER_PLANNING_FLOW_TIME_MEAN_H_

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"

namespace hh {

absl::StatusOr<FlowField> TimeMeanFlow(const FlowField& flow, double window_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_FLOW_TIME_MEAN_H_
