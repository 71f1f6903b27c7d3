#pragma once

// The inputs every dataset-reading command takes, declared once so that
// their names, checks and help text agree: positional dataset roots (ORG
// layout, formats.md s.2) or sequence image folders, and --split.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace org::apps {

// Adds the positional `name` (required) bound to `inputs` and `--split`
// bound to `split`; `split_help` says what the command does with it (e.g.
// "Split to train on"). Returns the positional option (to add checks).
CLI::Option* AddDatasetInputs(CLI::App* cmd, const std::string& name, std::vector<std::string>* inputs, std::string* split,
                      const std::string& split_help);

}  // namespace org::apps
