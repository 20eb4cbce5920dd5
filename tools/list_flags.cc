// AddListOption: CLI11 hands the text over whole (one value, never the next argument); the split and the empty-entry
// check are here, so the message quotes the text as typed.
#include "tools/list_flags.h"

namespace gridppo::tools {

CLI::Option* AddListOption(CLI::App& cmd, const std::string& name, std::vector<std::string>& list,
                           const std::string& help) {
  std::string shown;
  for (const std::string& entry : list) shown += (shown.empty() ? "" : ",") + entry;
  CLI::Option* option = cmd.add_option_function<std::string>(
      name,
      [&list, name](const std::string& text) {
        std::vector<std::string> entries;
        size_t begin = 0;
        while (true) {
          const size_t comma = text.find(',', begin);
          entries.push_back(text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
          if (entries.back().empty()) {
            throw CLI::ValidationError(
                name, "must be a comma-separated list with no empty entry (got '" + text + "')");
          }
          if (comma == std::string::npos) break;
          begin = comma + 1;
        }
        list = std::move(entries);
      },
      help);
  option->type_name("LIST");
  if (!shown.empty()) option->default_str(shown);
  return option;
}

}  // namespace gridppo::tools
