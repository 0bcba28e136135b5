// voxmatch evaluate DATASET --pairs FILE: quality of mined pairs against ground truth.

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/eval/metrics.hpp"
#include "voxmatch/io/objects_csv.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/pair_io.hpp"

namespace voxmatch::cli {
namespace {

struct EvaluateArgs {
  std::string dataset;
  std::filesystem::path pairs;
  eval::EvaluationOptions options;
  bool json = false;
  bool csv = false;
  io::ReadOptions read;
};

// (name, value) of every scalar metric, in print order; absent optional ones are left out.
std::vector<std::pair<std::string, double>> scalars(const eval::Evaluation& e) {
  std::vector<std::pair<std::string, double>> m = {
      {"episodes", static_cast<double>(e.episodes)},
      {"detections", static_cast<double>(e.detections)},
      {"pairs", static_cast<double>(e.pairs)},
      {"right_pairs", static_cast<double>(e.right_pairs)},
      {"truth_pairs", static_cast<double>(e.truth_pairs)},
      {"precision", e.precision},
      {"recall", e.recall},
      {"f1", e.f1}};
  if (e.reachable_truth_pairs) {
    m.emplace_back("reachable_truth_pairs", static_cast<double>(*e.reachable_truth_pairs));
    m.emplace_back("reachable_recall", *e.reachable_recall);
  }
  const std::vector<std::pair<std::string, double>> rest = {
      {"anchor_precision", e.anchor_precision},
      {"coverage", e.coverage},
      {"right_coverage", e.right_coverage},
      {"class_purity", e.class_purity},
      {"macro_precision", e.macro_precision},
      {"macro_recall", e.macro_recall},
      {"bcubed_precision", e.bcubed_precision},
      {"bcubed_recall", e.bcubed_recall},
      {"bcubed_f1", e.bcubed_f1},
      {"fowlkes_mallows", e.fowlkes_mallows},
      {"average_precision", e.average_precision}};
  m.insert(m.end(), rest.begin(), rest.end());
  if (e.median_view_angle_deg) m.emplace_back("median_view_angle_deg", *e.median_view_angle_deg);
  if (e.median_frame_gap) m.emplace_back("median_frame_gap", *e.median_frame_gap);
  return m;
}

std::string table(const eval::Evaluation& e, const std::string& pairs_file, double max_depth) {
  std::ostringstream out;
  char line[256];
  out << "evaluation of " << pairs_file << " (" << e.method
      << ") against ground truth: " << e.episodes << " episode" << (e.episodes == 1 ? "" : "s")
      << ", " << e.detections << " detections\n\n";
  std::snprintf(line, sizeof(line),
                "  pairs            %zu mined, %zu right, %zu true cross-frame pairs\n", e.pairs,
                e.right_pairs, e.truth_pairs);
  out << line;
  std::snprintf(line, sizeof(line), "  pair precision   %.3f\n  pair recall      %.3f", e.precision,
                e.recall);
  out << line;
  if (e.reachable_recall) {
    std::snprintf(line, sizeof(line), "   (%.3f of the %zu pairs reachable within %.2f m)",
                  *e.reachable_recall, *e.reachable_truth_pairs, max_depth);
    out << line;
  }
  std::snprintf(line, sizeof(line),
                "\n  pair F1          %.3f\n  average precision %.3f (precision-recall over the "
                "pair score)\n",
                e.f1, e.average_precision);
  out << line;
  std::snprintf(line, sizeof(line),
                "  anchors          precision %.3f, coverage %.3f (with a right positive %.3f)\n"
                "  same-class purity %.3f\n"
                "  balanced         macro precision %.3f, macro recall %.3f over classes\n",
                e.anchor_precision, e.coverage, e.right_coverage, e.class_purity, e.macro_precision,
                e.macro_recall);
  out << line;
  std::snprintf(line, sizeof(line),
                "  groups           B-cubed P %.3f R %.3f F1 %.3f, Fowlkes-Mallows %.3f\n",
                e.bcubed_precision, e.bcubed_recall, e.bcubed_f1, e.fowlkes_mallows);
  out << line;
  if (e.median_frame_gap) {
    out << "  right positives  median frame gap ";
    std::snprintf(line, sizeof(line), "%.1f", *e.median_frame_gap);
    out << line;
    if (e.median_view_angle_deg) {
      std::snprintf(line, sizeof(line), ", median angle between views %.1f deg",
                    *e.median_view_angle_deg);
      out << line;
    }
    out << "\n";
  }
  out << "\n  class          pairs*   right   truth*  precision  recall   (* directed: counted per "
         "detection)\n";
  for (const auto& c : e.per_class) {
    std::snprintf(line, sizeof(line), "  %-12s %8zu %7zu %8zu %10.3f %7.3f\n", c.label.c_str(),
                  c.predicted, c.right, c.truth, c.precision, c.recall);
    out << line;
  }
  return out.str();
}

int runEvaluate(const EvaluateArgs& args) {
  if (args.json && args.csv) throw OptionError("--json/--csv", "choose one output format");
  args.options.validate();
  std::vector<io::SessionReport> reports;
  const std::vector<Episode> episodes = io::readDataset(args.dataset, args.read, &reports);
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    if (!episodes[i].hasGroundTruth()) {
      throw DataError(reports[i].folder / "detections.csv", 1,
                      "no ground truth to evaluate against", "object_id column missing");
    }
  }
  std::vector<std::map<ObjectId, io::ObjectTruth>> objects(episodes.size());
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const auto file = reports[i].folder / "objects.csv";
    if (std::filesystem::exists(file)) objects[i] = io::readObjectsCsv(file);
  }
  const mining::PairSet pairs = mining::readPairsCsv(args.pairs, episodes);
  const eval::Evaluation e = eval::evaluate(episodes, pairs, objects, args.options);
  std::ostringstream out;
  if (args.json) {
    nlohmann::json j;
    j["method"] = e.method;
    j["pairs_file"] = args.pairs.string();
    j["max_depth_m"] = args.options.max_depth_m;
    for (const auto& [name, value] : scalars(e)) j[name] = value;
    j["per_class"] = nlohmann::json::array();
    for (const auto& c : e.per_class) {
      j["per_class"].push_back({{"label", c.label},
                                {"predicted", c.predicted},
                                {"right", c.right},
                                {"truth", c.truth},
                                {"precision", c.precision},
                                {"recall", c.recall}});
    }
    j["pr_curve"] = nlohmann::json::array();
    for (const auto& p : e.pr_curve) {
      j["pr_curve"].push_back(
          {{"threshold", p.threshold}, {"precision", p.precision}, {"recall", p.recall}});
    }
    out << j.dump(2) << '\n';
  } else if (args.csv) {
    out << "metric,value\n";
    for (const auto& [name, value] : scalars(e))
      out << name << ',' << io::formatDouble(value) << '\n';
    for (const auto& c : e.per_class) {
      out << "class." << c.label << ".precision," << io::formatDouble(c.precision) << '\n'
          << "class." << c.label << ".recall," << io::formatDouble(c.recall) << '\n';
    }
  } else {
    out << table(e, args.pairs.string(), args.options.max_depth_m);
  }
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerEvaluate(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* sub =
      app.add_subcommand("evaluate", "Score mined pairs against ground-truth object ids");
  sub->add_option("dataset", args->dataset, "the dataset the pairs were mined from")->required();
  sub->add_option("--pairs", args->pairs, "pairs.csv written by voxmatch mine")->required();
  sub->add_option("--max-depth", args->options.max_depth_m,
                  "max depth that defines 'reachable' truth pairs, m (match the miner's)")
      ->capture_default_str();
  sub->add_flag("--json", args->json, "print JSON (with per-class figures and the PR curve)");
  sub->add_flag("--csv", args->csv, "print metric,value CSV");
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop frames outside the trajectory's time span (as when mining)");
  sub->callback([args, &runner] { runner = [args] { return runEvaluate(*args); }; });
}

}  // namespace voxmatch::cli
