// voxmatch info DATASET [--json]: validate a dataset and describe it.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "voxmatch/core/in_order.hpp"
#include "voxmatch/core/summary.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::cli {
namespace {

struct InfoArgs {
  std::string dataset;
  bool json = false;
  io::ReadOptions read;
};

nlohmann::json toJson(const EpisodeSummary& s, const io::SessionReport* report) {
  nlohmann::json j = {{"episode", s.episode},
                      {"frames", s.frames},
                      {"detections", s.detections},
                      {"time_span_s", s.time_span_s},
                      {"path_length_m", s.path_length_m},
                      {"boxes_per_frame_mean", s.boxes_per_frame_mean},
                      {"boxes_per_frame_max", s.boxes_per_frame_max},
                      {"frames_with_detections", s.frames_with_detections}};
  if (s.episode == "total") j["episodes"] = s.episodes;
  if (report) {
    j["folder"] = report->folder.string();
    j["dropped_frames"] = report->dropped_frames;
    j["dropped_detections"] = report->dropped_detections;
  }
  if (s.ground_truth) {
    const GroundTruthSummary& g = *s.ground_truth;
    j["ground_truth"] = {{"objects", g.objects},
                         {"detections_per_object_min", g.detections_per_object_min},
                         {"detections_per_object_p10", g.detections_per_object_p10},
                         {"detections_per_object_p25", g.detections_per_object_p25},
                         {"detections_per_object_median", g.detections_per_object_median},
                         {"detections_per_object_p75", g.detections_per_object_p75},
                         {"detections_per_object_p90", g.detections_per_object_p90},
                         {"detections_per_object_max", g.detections_per_object_max},
                         {"false_positive_detections", g.false_positive_detections}};
  } else {
    j["ground_truth"] = nullptr;
  }
  return j;
}

std::string row(const EpisodeSummary& s, std::size_t dropped_frames) {
  char buffer[512];
  std::string truth = "        -       -     -";
  if (s.ground_truth) {
    char t[128];
    std::snprintf(t, sizeof(t), "%9zu %7.1f %5zu", s.ground_truth->objects,
                  s.ground_truth->detections_per_object_median,
                  s.ground_truth->detections_per_object_max);
    truth = t;
  }
  const std::string fp =
      s.ground_truth ? std::to_string(s.ground_truth->false_positive_detections) : "-";
  std::snprintf(buffer, sizeof(buffer), "%-24s %7zu %10zu %9.1f %9.1f %6.2f %4zu %s %9s %8zu",
                s.episode.c_str(), s.frames, s.detections, s.time_span_s, s.path_length_m,
                s.boxes_per_frame_mean, s.boxes_per_frame_max, truth.c_str(), fp.c_str(),
                dropped_frames);
  return buffer;
}

// What info keeps of a session: its summary, its detections per object and its report.
struct SessionInfo {
  EpisodeSummary summary;
  std::vector<std::size_t> detections_per_object;
  io::SessionReport report;
};

int runInfo(const InfoArgs& args) {
  args.read.validate();
  // Sessions are read and summarised on every core and let go in order, so memory is bounded
  // by the sessions in flight, not by the dataset.
  const std::vector<std::filesystem::path> sessions = io::listSessions(args.dataset);
  std::vector<EpisodeSummary> summaries;
  std::vector<io::SessionReport> reports;
  SummaryTotal totals;
  forEachInOrder(
      sessions.size(), args.read.threads,
      [&](std::size_t i) {
        SessionInfo info;
        const Episode episode = io::readSession(sessions[i], args.read, &info.report);
        info.summary = summarize(episode);
        info.detections_per_object = detectionsPerObject(episode);
        return info;
      },
      [&](std::size_t, SessionInfo& info) {
        totals.add(info.summary, info.detections_per_object);
        summaries.push_back(std::move(info.summary));
        reports.push_back(std::move(info.report));
      });
  const EpisodeSummary total = totals.total();
  std::size_t dropped_total = 0;
  std::size_t dropped_detections_total = 0;
  for (const auto& r : reports) {
    dropped_total += r.dropped_frames;
    dropped_detections_total += r.dropped_detections;
  }

  std::ostringstream out;
  if (args.json) {
    nlohmann::json j;
    j["dataset"] = args.dataset;
    j["episodes"] = nlohmann::json::array();
    for (std::size_t i = 0; i < summaries.size(); ++i) {
      j["episodes"].push_back(toJson(summaries[i], &reports[i]));
    }
    j["total"] = toJson(total, nullptr);
    j["total"]["dropped_frames"] = dropped_total;
    j["total"]["dropped_detections"] = dropped_detections_total;
    out << j.dump(2) << '\n';
  } else {
    out << "dataset " << args.dataset << ": " << summaries.size() << " episode"
        << (summaries.size() == 1 ? "" : "s") << ", valid\n\n";
    char header[512];
    std::snprintf(header, sizeof(header), "%-24s %7s %10s %9s %9s %6s %4s %9s %7s %5s %9s %8s",
                  "episode", "frames", "detections", "span_s", "path_m", "boxes/", "max", "objects",
                  "det/obj", "max", "false_pos", "dropped");
    out << header << '\n';
    std::snprintf(header, sizeof(header), "%-24s %7s %10s %9s %9s %6s %4s %9s %7s %5s %9s %8s", "",
                  "", "", "", "", "frame", "", "", "median", "", "", "frames");
    out << header << '\n';
    for (std::size_t i = 0; i < summaries.size(); ++i) {
      out << row(summaries[i], reports[i].dropped_frames) << '\n';
    }
    if (summaries.size() > 1) out << row(total, dropped_total) << '\n';
    if (total.ground_truth) {
      const GroundTruthSummary& g = *total.ground_truth;
      char line[256];
      std::snprintf(line, sizeof(line),
                    "\nviews per object (detections of each detected object): min %zu, p10 %.1f, "
                    "p25 %.1f, median %.1f, p75 %.1f, p90 %.1f, max %zu\n",
                    g.detections_per_object_min, g.detections_per_object_p10,
                    g.detections_per_object_p25, g.detections_per_object_median,
                    g.detections_per_object_p75, g.detections_per_object_p90,
                    g.detections_per_object_max);
      out << line;
    }
    if (summaries.size() > 1) {
      char line[128];
      std::snprintf(line, sizeof(line), "detections per episode: mean %.1f\n",
                    static_cast<double>(total.detections) / static_cast<double>(total.episodes));
      out << line;
    }
    if (dropped_total > 0) {
      out << "\ndropped " << dropped_total << " frames outside their trajectory, with "
          << dropped_detections_total << " detections\n";
    }
    if (!total.ground_truth) {
      out << "\n(ground-truth columns are '-' for episodes whose detections carry no object_id)\n";
    }
  }
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerInfo(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand(
      "info", "Validate a dataset (a session folder or a folder of them) and describe it");
  sub->add_option("dataset", args->dataset, "session folder, or folder of session folders")
      ->required();
  sub->add_flag("--json", args->json, "print JSON instead of a table");
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop (and count) frames outside the trajectory's time span instead of failing");
  sub->add_option("--max-box-outside-fraction", args->read.max_box_outside_fraction,
                  "how far a box may reach beyond the image, as a fraction of its size")
      ->capture_default_str();
  sub->callback([args, &runner] { runner = [args] { return runInfo(*args); }; });
}

}  // namespace voxmatch::cli
