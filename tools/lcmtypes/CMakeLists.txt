# Runtime LCM type registry (parse msgs/*.lcm, fingerprints, generic JSON decoding) and log reading.
add_library(juggler_lcmtypes STATIC lcm_decode.cpp log_reader.cpp channel_stats.cpp)
target_link_libraries(juggler_lcmtypes PUBLIC PkgConfig::LCM nlohmann_json::nlohmann_json juggler_msgs_schema)
