// The `org` command: only the table of subcommand groups, global flags and
// the mapping of errors to exit codes (0 ok, 1 runtime failure, 2 usage).

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/command_groups.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/version.h"

namespace {

// `org --help` lists one line per command; a command's long description
// moves to the top of its own --help (as its footer), its first sentence
// stays in the list.
void ShortenListedDescriptions(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    const std::string full = sub->get_description();
    size_t cut = full.find('\n');
    const size_t sentence = full.find(". ");
    if (sentence != std::string::npos && sentence < cut) cut = sentence;
    if (cut == std::string::npos && full.size() <= 100) continue;
    std::string first = full.substr(0, cut);
    if (first.size() > 100) first = first.substr(0, first.rfind(' ', 97)) + "...";
    const std::string footer = sub->get_footer();
    sub->footer(full + (footer.empty() ? "" : "\n\n" + footer));
    sub->description(first);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "org: find small obstacles on reflective floors with one camera and wheel odometry.\n"
      "Calibrate a robot, record and label sequences, train, detect and evaluate\n"
      "(the method of Xue et al., IJCV 2023)."};
  app.name("org");
  app.set_version_flag("--version", std::string("org ") + org::kVersion);
  bool verbose = false;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "Print debug messages");
  app.add_flag("-q,--quiet", quiet, "Print only errors (no progress, no summaries on stderr)");
  app.require_subcommand(1);
  app.fallthrough();
  app.footer("Run 'org <command> --help' for the options of a command.");
  app.parse_complete_callback([&] {
    org::SetVerbosity(quiet ? org::Verbosity::kQuiet : verbose ? org::Verbosity::kVerbose : org::Verbosity::kNormal);
  });

  org::apps::AddDatasetCommands(app);
  org::apps::AddSimCommands(app);
  org::apps::AddDetectCommands(app);
  org::apps::AddEvalCommands(app);
  org::apps::AddCalibCommands(app);
  org::apps::AddCaptureCommands(app);
  org::apps::AddAnnotateCommands(app);
  org::apps::AddImportCommands(app);
  ShortenListedDescriptions(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const org::UsageError& e) {
    std::fprintf(stderr, "org: usage error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "org: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
