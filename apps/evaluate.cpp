// voxmatch evaluate DATASET --pairs FILE [--pairs FILE …] [--pr-png FILE]: quality of mined
// pairs against ground truth; several pairs files are evaluated on the same dataset and shown
// side by side, and their precision–recall curves drawn on one chart.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "scoring.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/dist/cluster.hpp"
#include "voxmatch/eval/explain.hpp"
#include "voxmatch/eval/metrics.hpp"
#include "voxmatch/eval/plot.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/mining_options.hpp"

namespace voxmatch::cli {
namespace {

struct EvaluateArgs {
  std::string dataset;
  std::vector<std::filesystem::path> pairs;
  std::optional<std::filesystem::path> pr_png;
  eval::EvaluationOptions options;
  std::optional<double> max_depth;  ///< default: the run.yaml beside the pairs files, or 0.7
  bool json = false;
  bool csv = false;
  bool explain = false;
  double same_place_m = eval::ExplainOptions{}.same_place_m;
  io::ReadOptions read;
};

std::string explanation(const eval::FalsePairBreakdown& b, const std::string& name) {
  std::ostringstream out;
  char line[160];
  out << "\nwrong pairs of " << name << " by cause: " << b.wrong_pairs << " of " << b.pairs << "\n";
  for (const auto& c : b.causes) {
    std::snprintf(line, sizeof(line), "  %-16s %8zu  %5.1f %%\n", c.cause.c_str(), c.pairs,
                  100.0 * c.share);
    out << line;
  }
  return out.str();
}

nlohmann::json explanationJson(const eval::FalsePairBreakdown& b) {
  nlohmann::json j;
  j["pairs"] = b.pairs;
  j["wrong_pairs"] = b.wrong_pairs;
  j["causes"] = nlohmann::json::array();
  for (const auto& c : b.causes) {
    j["causes"].push_back({{"cause", c.cause}, {"pairs", c.pairs}, {"share", c.share}});
  }
  return j;
}

std::string table(const eval::Evaluation& e, const std::string& pairs_file, double max_depth,
                  double target) {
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
                "pair score)\n  recall at precision %.2f: %.3f (the best score threshold)\n",
                e.f1, e.average_precision, target, e.recall_at_precision);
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

nlohmann::json toJson(const eval::Evaluation& e, const std::filesystem::path& pairs_file,
                      double max_depth) {
  nlohmann::json j;
  j["method"] = e.method;
  j["pairs_file"] = pairs_file.string();
  j["max_depth_m"] = max_depth;
  for (const auto& [name, value] : eval::scalarMetrics(e)) j[name] = value;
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
  return j;
}

// Column names for side-by-side output: the methods when they differ, else the files.
std::vector<std::string> columnNames(const std::vector<eval::Evaluation>& evaluations,
                                     const std::vector<std::filesystem::path>& files) {
  std::set<std::string> methods;
  for (const auto& e : evaluations) methods.insert(e.method);
  std::vector<std::string> names;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    names.push_back(methods.size() == evaluations.size() ? evaluations[i].method
                                                         : files[i].string());
  }
  return names;
}

std::string sideBySide(const std::vector<eval::Evaluation>& evaluations,
                       const std::vector<std::string>& names) {
  std::ostringstream out;
  const auto& first = evaluations.front();
  out << "evaluation against ground truth: " << first.episodes << " episode"
      << (first.episodes == 1 ? "" : "s") << ", " << first.detections << " detections, "
      << first.truth_pairs << " true cross-frame pairs\n\n";
  std::size_t width = 12;
  for (const auto& n : names) width = std::max(width, n.size() + 2);
  char cell[64];
  out << "  " << std::string(26, ' ');
  for (const auto& n : names) out << std::string(width - n.size(), ' ') << n;
  out << "\n";
  // The metrics every evaluation has, in eval::scalarMetrics() order.
  const auto rows = eval::scalarMetrics(first);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string& name = rows[r].first;
    if (name == "episodes" || name == "detections" || name == "truth_pairs" ||
        name == "reachable_truth_pairs") {
      continue;
    }
    out << "  " << name << std::string(26 - std::min<std::size_t>(26, name.size()), ' ');
    for (const auto& e : evaluations) {
      double value = 0.0;
      bool found = false;
      for (const auto& [n, v] : eval::scalarMetrics(e)) {
        if (n == name) {
          value = v;
          found = true;
        }
      }
      const bool count = name == "pairs" || name == "right_pairs";
      if (!found) {
        std::snprintf(cell, sizeof(cell), "%*s", static_cast<int>(width), "-");
      } else if (count) {
        std::snprintf(cell, sizeof(cell), "%*.0f", static_cast<int>(width), value);
      } else {
        std::snprintf(cell, sizeof(cell), "%*.3f", static_cast<int>(width), value);
      }
      out << cell;
    }
    out << "\n";
  }
  return out.str();
}

// The max depth the pairs were mined with: from the run.yaml manifests beside the pairs files
// (mining_options.hpp), which must agree; std::nullopt when there is none.
std::optional<double> manifestMaxDepth(const std::vector<std::filesystem::path>& pairs) {
  std::optional<double> depth;
  for (const auto& file : pairs) {
    const auto manifest = file.parent_path() / "run.yaml";
    if (!std::filesystem::exists(manifest)) continue;
    const double d = mining::readMiningManifest(manifest).maxDepth();
    if (depth && *depth != d) {
      throw OptionError("--max-depth",
                        "the pairs files were mined with different max depths: give one",
                        io::formatDouble(*depth) + ", " + io::formatDouble(d));
    }
    depth = d;
  }
  return depth;
}

// Each rank (one, started plainly) reads its share of the sessions and every pairs file's rows
// of them and tallies its episodes; rank 0 combines the tallies in dataset order, which gives
// the figures of eval::evaluate on the whole dataset.
Scores score(const EvaluateArgs& args, const eval::ExplainOptions& explain_options,
             dist::Cluster& cluster) {
  const ScoringShare share = readScoringShare(cluster, args.dataset, args.read, "evaluate");
  return scoreShare(cluster, share, args.pairs,
                    std::vector<eval::EvaluationOptions>(args.pairs.size(), args.options),
                    args.explain ? &explain_options : nullptr);
}

int runEvaluate(const EvaluateArgs& args_in) {
  EvaluateArgs args = args_in;
  if (args.json && args.csv) throw OptionError("--json/--csv", "choose one output format");
  if (args.pairs.empty()) throw OptionError("--pairs", "give at least one pairs file", "none");
  if (args.max_depth) {
    args.options.max_depth_m = *args.max_depth;
  } else if (const auto depth = manifestMaxDepth(args.pairs)) {
    args.options.max_depth_m = *depth;
  }
  args.options.validate();
  if (args.pr_png && args.pr_png->extension() != ".png") {
    throw OptionError("--pr-png", "must name a .png file", args.pr_png->string());
  }
  if (args.pr_png) {
    std::vector<io::InputPath> inputs = {{"the dataset", args.dataset}};
    for (const auto& file : args.pairs) inputs.push_back({"the --pairs input", file});
    io::requireOutputApart("--pr-png", *args.pr_png, inputs);
  }
  if (args.explain && args.csv) throw OptionError("--explain", "not with --csv", "--csv");
  eval::ExplainOptions explain_options;
  explain_options.same_place_m = args.same_place_m;
  explain_options.max_depth_m = args.options.max_depth_m;
  if (args.explain) explain_options.validate();
  dist::Cluster& cluster = dist::Cluster::world();
  Scores scores = score(args, explain_options, cluster);
  if (!cluster.root()) return kExitOk;
  const std::vector<eval::Evaluation>& evaluations = scores.evaluations;
  const std::vector<eval::FalsePairBreakdown>& breakdowns = scores.breakdowns;
  const std::vector<std::string> names = columnNames(evaluations, args.pairs);
  if (args.pr_png) {
    std::vector<eval::Series> curves;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
      curves.push_back(eval::prSeries(evaluations[i], names[i]));
    }
    eval::writeChartPng(*args.pr_png,
                        eval::prChart("Precision-recall over the pair score", std::move(curves)));
  }
  std::ostringstream out;
  if (args.json) {
    const auto entry = [&](std::size_t i) {
      nlohmann::json j = toJson(evaluations[i], args.pairs[i], args.options.max_depth_m);
      if (args.explain) j["wrong_pairs_by_cause"] = explanationJson(breakdowns[i]);
      return j;
    };
    if (evaluations.size() == 1) {
      out << entry(0).dump(2) << '\n';
    } else {
      nlohmann::json j;
      j["evaluations"] = nlohmann::json::array();
      for (std::size_t i = 0; i < evaluations.size(); ++i) j["evaluations"].push_back(entry(i));
      out << j.dump(2) << '\n';
    }
  } else if (args.csv) {
    // One file: metric,value; several: one column per file.
    out << "metric";
    if (evaluations.size() == 1) {
      out << ",value";
    } else {
      for (const auto& n : names) out << ',' << n;
    }
    out << '\n';
    for (const auto& [name, value] : eval::scalarMetrics(evaluations[0])) {
      out << name;
      for (const auto& e : evaluations) {
        out << ',';
        for (const auto& [n, v] : eval::scalarMetrics(e)) {
          if (n == name) out << io::formatDouble(v);
        }
      }
      out << '\n';
    }
    for (const auto& c : evaluations[0].per_class) {
      for (const char* what : {"precision", "recall"}) {
        out << "class." << c.label << '.' << what;
        for (const auto& e : evaluations) {
          out << ',';
          for (const auto& other : e.per_class) {
            if (other.label == c.label) {
              out << io::formatDouble(std::string(what) == "precision" ? other.precision
                                                                       : other.recall);
            }
          }
        }
        out << '\n';
      }
    }
  } else if (evaluations.size() == 1) {
    out << table(evaluations[0], args.pairs[0].string(), args.options.max_depth_m,
                 args.options.target_precision);
  } else {
    out << sideBySide(evaluations, names);
  }
  if (args.explain && !args.json) {
    for (std::size_t i = 0; i < breakdowns.size(); ++i) out << explanation(breakdowns[i], names[i]);
  }
  if (args.pr_png) {
    if (!args.json && !args.csv) out << "\nwrote " << args.pr_png->string() << "\n";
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
  sub->add_option("--pairs", args->pairs,
                  "pairs.csv written by voxmatch mine; repeat to compare several side by side")
      ->required();
  sub->add_option("--pr-png", args->pr_png,
                  "write the precision-recall curves of every pairs file to this PNG");
  sub->add_option("--max-depth", args->max_depth,
                  "max depth that defines 'reachable' truth pairs, m (default: the miner's, from "
                  "the run.yaml beside the pairs files; else " +
                      io::formatDouble(eval::EvaluationOptions{}.max_depth_m) + ")");
  sub->add_option("--target-precision", args->options.target_precision,
                  "precision of the high-precision operating point (recall_at_precision)")
      ->capture_default_str();
  sub->add_flag("--json", args->json, "print JSON (with per-class figures and the PR curve)");
  sub->add_flag("--csv", args->csv, "print metric,value CSV");
  sub->add_flag("--explain", args->explain,
                "classify the wrong pairs by cause (false positive, unlocated object, same "
                "place, depth ambiguity, other; docs/method.md)");
  sub->add_option("--same-place", args->same_place_m,
                  "--explain: object centres closer than this are one place, m")
      ->capture_default_str();
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop frames outside the trajectory's time span (as when mining)");
  sub->callback([args, &runner] { runner = [args] { return runEvaluate(*args); }; });
}

}  // namespace voxmatch::cli
