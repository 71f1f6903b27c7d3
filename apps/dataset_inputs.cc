#include "apps/dataset_inputs.h"

namespace org::apps {

CLI::Option* AddDatasetInputs(CLI::App* cmd, const std::string& name, std::vector<std::string>* inputs, std::string* split,
                      const std::string& split_help) {
  CLI::Option* positional = cmd->add_option(name, *inputs,
                  "Dataset roots (ORG layout, formats.md s.2: folders holding image/, odometry/, ...) or sequence\n"
                  "image folders ROOT/image/<split>/<scene>/<seq>; several may be given");
  positional->required();
  cmd->add_option("--split", *split, split_help + " (train, test; '' = all)")->capture_default_str();
  return positional;
}

}  // namespace org::apps
