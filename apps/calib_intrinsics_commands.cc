// org calib intrinsics: subcommands of this group (filled in by its issue).

#include "apps/command_groups.h"

namespace org::apps {

void AddCalibIntrinsicsCommands(CLI::App& calib) { (void)calib; }

}  // namespace org::apps
