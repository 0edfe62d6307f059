# The LCM edge shared by the processes: checked (never crashing) subscriptions, kernel channel filters,
# messages read straight from the socket on hot paths.
add_library(juggler_bus STATIC receive_filter.cpp datagram_receiver.cpp)
target_link_libraries(juggler_bus PUBLIC juggler_msgs juggler_msgs_schema juggler_common)  # the schema length check
