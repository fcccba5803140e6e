# hh_auth: API keys per operator (SQLite key store) and per-key rate limits.
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)

add_library(hh_auth key_store.cc rate_limit.cc)
target_link_libraries(hh_auth PUBLIC hh_planning hh_storage SQLite::SQLite3 OpenSSL::Crypto)
