# Writes OUT, a C++ file holding the text of every MSGS_DIR/*.lcm as raw strings: the message schema built into
# the binaries (they check messages against it with no source tree at run time).
file(GLOB files ${MSGS_DIR}/*.lcm)
list(SORT files)
set(body "")
foreach(f ${files})
  file(READ ${f} text)
  get_filename_component(name ${f} NAME)
  string(APPEND body "      {\"${name}\", R\"lcmtext(${text})lcmtext\"},\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from msgs/*.lcm by msgs/embed.cmake at build time.\n#include \"msgs/embedded_msgs.hpp\"\n\nnamespace juggler::msgs {\n\nconst std::vector<std::pair<std::string, std::string>>& embedded_lcm_files() {\n  static const std::vector<std::pair<std::string, std::string>> files{\n${body}  };\n  return files;\n}\n\n}  // namespace juggler::msgs\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
