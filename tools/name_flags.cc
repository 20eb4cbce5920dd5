// The one rule: not empty; see name_flags.h.
#include "tools/name_flags.h"

namespace gridppo::tools {

CLI::Validator NonEmpty(const std::string& what) {
  return CLI::Validator(
      [what](std::string& text) -> std::string { return text.empty() ? "must name " + what + " (got '')" : ""; },
      "NON-EMPTY");
}

}  // namespace gridppo::tools
