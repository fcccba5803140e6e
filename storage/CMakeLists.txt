# hh_storage: the forecast catalog (SQLite) and checksummed, memory-mappable blob files.
find_package(SQLite3 REQUIRED)

add_library(hh_storage
  fs_util.cc
  hash.cc
  blob.cc
  forecast_blob.cc
  value_blob.cc
  risk_map_blob.cc
  sqlite_util.cc
  catalog.cc
  sqlite_catalog.cc
)
target_link_libraries(hh_storage PUBLIC hh_planning SQLite::SQLite3)
