// The message schema built into every binary: the text of each msgs/*.lcm at build time (msgs/embed.cmake).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace juggler::msgs {

//! (file name, text) of every msgs/*.lcm, sorted by name.
const std::vector<std::pair<std::string, std::string>>& embedded_lcm_files();

}  // namespace juggler::msgs
