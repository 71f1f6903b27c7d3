// org eval: subcommands of this group (filled in by its issue).

#include "apps/command_groups.h"

namespace org::apps {

void AddEvalCommands(CLI::App& root) { (void)root; }

}  // namespace org::apps
