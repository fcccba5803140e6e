# hh_metrics: Prometheus metrics registry, text exposition format 0.0.4.
add_library(hh_metrics metrics.cc)
target_link_libraries(hh_metrics PUBLIC hh_planning absl::span)
