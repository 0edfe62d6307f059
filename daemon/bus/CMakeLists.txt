# The LCM edge shared by the robot-side processes: checked (never crashing) subscriptions.
add_library(juggler_bus INTERFACE)
target_link_libraries(juggler_bus INTERFACE juggler_msgs juggler_msgs_schema)  # the schema length check
