# The server, one folder per stage of the data flow (docs/architecture.md), bottom to top:
#   planning  (hh_proto_json, hh_planning)        the maths: grids, flows, HJ solves, headings
#   storage/  (hh_storage, at the top level)       catalogue, blobs, value store
#   ingest    (hh_netcdf_io, hh_bathy, hh_ingest)  model output and bathymetry in, the inbox
#   sim       (hh_sim, hh_synth, hh_eval)          vessels in closed loop, synthetic oceans, eval
#   serving   (hh_errors, hh_wire, hh_metrics, hh_auth, hh_serving)  state, jobs, the API
#   transport (hh_rest, hh_daemon, hitchhiked)     REST and gRPC front ends, the process
#   tools     (hitchhike)                          the CLI: offline tools and client commands
# A target links only targets of its own stage or below; scripts/check-layers.sh fails on an
# #include that runs upward.
foreach(stage planning ingest sim serving transport tools)
  add_subdirectory(${stage})
endforeach()
