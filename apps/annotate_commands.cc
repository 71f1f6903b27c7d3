// org annotate labels | ground-pairs | history | import | stats: label floors
// and obstacles and mark ground point pairs in the browser (annotate/), list
// and restore the versions every save keeps, plus two non-interactive helpers.

#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "annotate/annotate_server.h"
#include "annotate/frame_history.h"
#include "annotate/label_polygons.h"
#include "annotate/label_stats.h"
#include "apps/command_groups.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::apps {
namespace {

struct ServeCommand {
  std::string root;
  annotate::SequenceFilter filter;
  annotate::AnnotateServerOptions server;
  std::vector<int> frames;  // ground-pairs: A B
  std::string output;
};

// Serves until Ctrl+C (SIGINT) or SIGTERM, then stops cleanly and prints the
// summary. The signals are blocked before the server's threads start so that
// only sigwait() here receives them.
int Serve(annotate::AnnotateServer& server, const std::string& what) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  server.Start();
  std::printf("org annotate %s: open %s in a browser (%zu frames)\n", what.c_str(), server.Url().c_str(),
              server.num_frames());
  std::printf("  over SSH: ssh -L %d:127.0.0.1:%d <robot>, then open http://127.0.0.1:%d/?token=%s here\n",
              server.port(), server.port(), server.port(), server.token().c_str());
  std::printf("  the token is this run's secret: without it the server answers nothing\n");
  std::printf("  press Ctrl+C to stop\n");
  std::fflush(stdout);
  int received = 0;
  sigwait(&signals, &received);
  server.Stop();
  const annotate::AnnotateServerSummary s = server.Summary();
  std::printf(
      "stopped: %d label(s) saved, ground_pairs.yaml written %d time(s), %d version(s) restored, %d request(s) "
      "refused\n",
      s.labels_saved, s.pairs_saved, s.restored, s.requests_refused);
  return 0;
}

void AddFilterOptions(CLI::App* cmd, annotate::SequenceFilter* filter) {
  cmd->add_option("--split", filter->split, "Only sequences of this split (train/test); default any");
  cmd->add_option("--scene", filter->scene, "Only sequences of this scene; default any");
  cmd->add_option("--seq", filter->seq, "Only the sequence with this three-digit number; default any");
}

void AddServerOptions(CLI::App* cmd, annotate::AnnotateServerOptions* o) {
  cmd->add_option("--host", o->host,
                  "Address to bind. The default serves this machine only; over SSH forward the port instead\n"
                  "of binding 0.0.0.0, which would expose the dataset to the network")
      ->capture_default_str();
  cmd->add_option("--port", o->port, "TCP port (0: any free port)")->capture_default_str();
  cmd->add_option("--max-body-bytes", o->max_body_bytes, "Largest request body accepted (413 above)")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads answering requests")->capture_default_str();
  cmd->add_option("--allow-host", o->allow_hosts,
                  "Further name the browser may use for this server (Host header), e.g. the machine's name\n"
                  "with --host 0.0.0.0; 127.0.0.1, localhost, [::1] and --host always work. Requests naming\n"
                  "any other host are refused (a foreign page re-binding its DNS name to this machine)");
  cmd->add_option("--history", o->history_versions,
                  "Earlier versions kept per label (and per point-pair file) in ROOT/.org-annotate/history/;\n"
                  "every save keeps the file it replaces, the oldest beyond this count are removed")
      ->capture_default_str();
}

constexpr const char* kSecurityNote =
    "The server answers only requests that name it as Host (127.0.0.1, localhost, [::1], --host,\n"
    "--allow-host) with its port, that write only from its own page (Origin/Referer), and that carry\n"
    "this run's secret: open the printed URL (it ends in /?token=...); the page keeps the token in a\n"
    "cookie. Refused requests get a 403 with a JSON error and touch nothing.";

}  // namespace

void AddAnnotateCommands(CLI::App& root) {
  CLI::App* group = root.add_subcommand(
      "annotate",
      "Label floors and obstacles, and mark ground point pairs, in a browser page served locally.\n"
      "labels and ground-pairs print a URL on 127.0.0.1 (works over `ssh -L`); import and stats\n"
      "work without a browser.");
  group->require_subcommand(1);

  auto labels = std::make_shared<ServeCommand>();
  CLI::App* l = group->add_subcommand(
      "labels",
      "Serve a page to label the frames of a dataset: polygon (click points, close, drag vertices),\n"
      "brush and eraser with a size, fill, classes floor (1), obstacle (2.., one id per instance)\n"
      "and unlabelled (0), undo/redo, zoom and pan, label opacity, copy the previous frame's labels,\n"
      "next/previous frame and progress (labelled/total); keyboard shortcuts are listed on the page.\n"
      "Saving writes gtCoarse_Segmentation/<split>/<scene>/<scene>_<seq>_<frame>_gtCoarse_labelIds.png\n"
      "(formats.md s.2: 8-bit single channel) atomically; images are never written.\n"
      "Every save first keeps the label it replaces (ROOT/.org-annotate/history/, see `org annotate\n"
      "history`); the page lists a frame's versions and restores one.\n"
      "Example: org annotate labels data/my-root --split train --port 8765");
  l->footer(kSecurityNote);
  l->add_option("root", labels->root, "Dataset root (ORG layout, formats.md s.2)")->required()->check(CLI::ExistingDirectory);
  AddFilterOptions(l, &labels->filter);
  AddServerOptions(l, &labels->server);
  l->callback([labels] {
    annotate::LabelSessionOptions session;
    session.root = labels->root;
    session.filter = labels->filter;
    auto server = annotate::AnnotateServer::ForLabels(session, labels->server);
    Serve(*server, "labels");
  });

  auto pairs = std::make_shared<ServeCommand>();
  CLI::App* g = group->add_subcommand(
      "ground-pairs",
      "Serve a page showing frames A and B of one sequence side by side: click a floor point in one,\n"
      "then the same point in the other; pairs are listed, editable and deletable, and from four\n"
      "pairs on each pair's transfer error under the homography fitted to all of them is shown, so\n"
      "a bad click stands out. Saving writes ground_pairs.yaml (formats.md s.6) with both frames'\n"
      "odometry poses, the input of `org calib ground`.\n"
      "Every save first keeps the file it replaces (ROOT/.org-annotate/history/ground_pairs/).\n"
      "Example: org annotate ground-pairs data/my-root --frames 1 9 --out data/my-root/ground_pairs.yaml");
  g->footer(kSecurityNote);
  g->add_option("root", pairs->root, "Dataset root (ORG layout, formats.md s.2)")->required()->check(CLI::ExistingDirectory);
  g->add_option("--frames", pairs->frames, "Frame numbers A B (1-based, as in the file names)")
      ->required()
      ->expected(2);
  g->add_option("-o,--out", pairs->output, "Output file (default: ROOT/ground_pairs.yaml)");
  AddFilterOptions(g, &pairs->filter);
  AddServerOptions(g, &pairs->server);
  g->callback([pairs] {
    annotate::GroundPairsSessionOptions session;
    session.root = pairs->root;
    session.filter = pairs->filter;
    session.frame_a = pairs->frames.at(0);
    session.frame_b = pairs->frames.at(1);
    session.output = pairs->output;
    auto server = annotate::AnnotateServer::ForGroundPairs(session, pairs->server);
    Serve(*server, "ground-pairs");
  });

  auto hist = std::make_shared<annotate::FrameHistoryOptions>();
  auto hist_root = std::make_shared<std::string>();
  auto hist_pairs = std::make_shared<std::string>();
  CLI::App* h = group->add_subcommand(
      "history",
      "List the versions of a frame's label that the label server kept (every save keeps the file it\n"
      "replaces in ROOT/.org-annotate/history/<split>/<frame name>/<UTC time>.png), newest first,\n"
      "numbered 1, 2, ...; with --restore K put version K back, byte for byte, after keeping the\n"
      "current label (so a restore can be undone the same way). --pairs does the same for a\n"
      "ground_pairs.yaml written by `org annotate ground-pairs`. Best run while no server is saving.\n"
      "Example: org annotate history data/my-root --frame 01_Hall_001_0000003 --restore 2");
  h->add_option("root", *hist_root, "Dataset root (ORG layout)")->required()->check(CLI::ExistingDirectory);
  h->add_option("--frame", hist->frame,
                "The frame: its name (<scene>_<seq>_<frame>) or its number (with --split/--scene/--seq\n"
                "when several sequences have it)");
  h->add_option("--pairs", *hist_pairs, "Instead of a frame: a point-pair file (e.g. ROOT/ground_pairs.yaml)");
  h->add_option("--restore", hist->restore, "Version to restore: 1 is the newest, 2 the one before..., or its id");
  h->add_option("--history", hist->max_versions, "Versions kept per file, as the server's --history")
      ->capture_default_str();
  AddFilterOptions(h, &hist->filter);
  h->callback([hist, hist_root, hist_pairs] {
    hist->root = *hist_root;
    hist->pairs = *hist_pairs;
    const annotate::FrameHistoryResult r = annotate::RunFrameHistory(*hist);
    if (r.restored) {
      std::printf("restored %s from version %s (%s)\n", r.target.string().c_str(), r.restored->id.c_str(),
                  r.restored->path.string().c_str());
      if (r.kept) std::printf("kept the replaced file as version %s\n", r.kept->id.c_str());
      return;
    }
    std::printf("%s: %zu saved version(s), newest first (%s)\n", r.what.c_str(), r.versions.size(),
                r.target.string().c_str());
    for (size_t k = 0; k < r.versions.size(); ++k) {
      std::printf("%3zu  %s  %ju bytes\n", k + 1, r.versions[k].id.c_str(), r.versions[k].bytes);
    }
  });

  auto import = std::make_shared<annotate::ImportPolygonsOptions>();
  std::string polygons_path, import_root;
  CLI::App* i = group->add_subcommand(
      "import",
      "Paint polygons from a JSON file into label PNGs (formats.md s.2), for scripted or external\n"
      "labels. The file: {\"format\": \"org-label-polygons/1\", \"root\": \"...\", \"frames\": [{\"split\",\n"
      "\"scene\", \"seq\", \"frame\": n, \"polygons\": [{\"label\": 1, \"points\": [[x, y], ...]}]}]};\n"
      "polygons are painted in order, pixel centres inside (even-odd), as the page's polygon tool.\n"
      "Every frame is checked before any label is written.\n"
      "Example: org annotate import --polygons floor.json --root data/my-root");
  i->add_option("--polygons", import->polygons_path, "Polygons JSON file (org-label-polygons/1)")
      ->required()
      ->check(CLI::ExistingFile);
  i->add_option("--root", import->root, "Dataset root (default: the file's \"root\", relative to the file)");
  i->add_flag("--merge", import->merge, "Paint over existing labels instead of starting from unlabelled");
  i->callback([import] {
    import->quiet = GetVerbosity() == Verbosity::kQuiet;
    const annotate::ImportPolygonsSummary s = annotate::RunImportPolygonsImpl(*import);
    for (const auto& path : s.written) std::printf("wrote %s\n", path.string().c_str());
    std::printf("imported %d polygon(s) into %d label file(s)\n", s.polygons_painted, s.frames_written);
  });

  auto stats = std::make_shared<annotate::LabelStatsOptions>();
  auto stats_root = std::make_shared<std::string>();
  CLI::App* s = group->add_subcommand(
      "stats",
      "Print per sequence: frames, labelled frames, the share of labelled pixels that are\n"
      "unlabelled (0), floor (1) and obstacle (2..), obstacle instances (8-connected components of\n"
      "label > 1, formats.md s.2) and distinct obstacle ids.\n"
      "Example: org annotate stats data/my-root --split train");
  s->add_option("root", *stats_root, "Dataset root (ORG layout)")->required()->check(CLI::ExistingDirectory);
  AddFilterOptions(s, &stats->filter);
  s->callback([stats, stats_root] {
    stats->root = *stats_root;
    stats->quiet = GetVerbosity() == Verbosity::kQuiet;
    const annotate::LabelStats result = annotate::RunLabelStatsImpl(*stats);
    std::fputs(result.Table().c_str(), stdout);
    std::printf("%zu of %zu frames labelled in %zu sequence(s)\n", result.total.labelled, result.total.frames,
                result.sequences.size());
  });
}

}  // namespace org::apps
