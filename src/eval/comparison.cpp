#include "voxmatch/eval/comparison.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <type_traits>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/miner.hpp"
#include "voxmatch/sim/home.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::eval {
namespace {

std::string fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

// "2 cm", "0.5 cm", "25 cm": voxel edges as people say them.
std::string centimetres(double metres) {
  const double cm = metres * 100.0;
  char text[32];
  std::snprintf(text, sizeof(text), "%g cm", std::round(cm * 1000.0) / 1000.0);
  return text;
}

bool validName(const std::string& name) {
  if (name.empty() || name.size() > 100) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_' || c == '.';
  });
}

template <typename T>
bool hasRepeats(const std::vector<T>& values) {
  const std::set<T> unique(values.begin(), values.end());
  return unique.size() != values.size();
}

std::string joinNumbers(const std::vector<double>& values) {
  std::string out;
  for (double v : values) out += (out.empty() ? "" : ",") + io::formatDouble(v);
  return out;
}

double detectionsPerSecond(const RunResult& r) {
  return r.seconds > 0.0 ? static_cast<double>(r.evaluation.detections) / r.seconds : 0.0;
}

// Results grouped by dataset, datasets in first-seen order.
std::vector<std::pair<std::string, std::vector<const RunResult*>>> byDataset(
    std::span<const RunResult> results) {
  std::vector<std::pair<std::string, std::vector<const RunResult*>>> groups;
  for (const RunResult& r : results) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.first == r.setting.dataset; });
    if (it == groups.end()) {
      groups.emplace_back(r.setting.dataset, std::vector<const RunResult*>{});
      it = groups.end() - 1;
    }
    it->second.push_back(&r);
  }
  return groups;
}

// The distinct values of `key` over the runs, in first-seen order.
template <typename Key>
auto distinct(const std::vector<const RunResult*>& runs, Key key) {
  std::vector<std::decay_t<decltype(key(*runs.front()))>> values;
  for (const RunResult* r : runs) {
    auto v = key(*r);
    if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
  }
  return values;
}

std::vector<double> depthsOf(const std::vector<const RunResult*>& runs) {
  return distinct(runs, [](const RunResult& r) { return r.setting.max_depth_m; });
}

std::vector<std::string> variantsOf(const std::vector<const RunResult*>& runs) {
  return distinct(runs, [](const RunResult& r) { return r.setting.variant(); });
}

// YAML helpers: every error names the file and the line of the offending node.
struct YamlReader {
  std::filesystem::path file;

  [[nodiscard]] std::size_t line(const YAML::Node& node) const {
    return static_cast<std::size_t>(node.Mark().line + 1);
  }
  [[nodiscard]] std::string scalar(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) throw DataError(file, line(node), key + ": expected a value");
    return node.Scalar();
  }
  // A map key: a plain name (a list or map as a key is an error, not yaml-cpp's exception).
  [[nodiscard]] std::string key(const YAML::Node& node) const {
    if (!node.IsScalar()) throw DataError(file, line(node), "expected a key name");
    return node.Scalar();
  }
  [[nodiscard]] double number(const YAML::Node& node, const std::string& key) const {
    return io::parseDouble(scalar(node, key), file, line(node), key);
  }
  [[nodiscard]] bool boolean(const YAML::Node& node, const std::string& key) const {
    const std::string text = scalar(node, key);
    if (text == "true") return true;
    if (text == "false") return false;
    throw DataError(file, line(node), key + ": expected true or false", text);
  }
  // A sequence of values, or one value.
  [[nodiscard]] std::vector<YAML::Node> items(const YAML::Node& node,
                                              const std::string& key) const {
    std::vector<YAML::Node> out;
    if (node.IsSequence()) {
      for (const auto& item : node) out.push_back(item);
    } else if (node.IsScalar()) {
      out.push_back(node);
    } else {
      throw DataError(file, line(node), key + ": expected a value or a list");
    }
    return out;
  }
  // A list of numbers, or a scalar parsed by parseNumberList ("0.5:1.0:0.1", "0.5,0.7").
  [[nodiscard]] std::vector<double> numbers(const YAML::Node& node, const std::string& key) const {
    if (node.IsScalar()) {
      try {
        return parseNumberList(node.Scalar(), key);
      } catch (const OptionError& e) {
        throw DataError(file, line(node), e.what());
      }
    }
    std::vector<double> out;
    for (const auto& item : items(node, key)) out.push_back(number(item, key));
    return out;
  }
};

}  // namespace

std::string RunSetting::id() const {
  std::string id = dataset + "_" + method + "_d" + fixed(max_depth_m, 2);
  if (voxel_size_m) id += "_v" + fixed(*voxel_size_m, 3);
  if (carve) id += *carve ? "_carve" : "_nocarve";
  return id;
}

std::string RunSetting::variant() const {
  std::string v = method;
  if (voxel_size_m) v += " " + centimetres(*voxel_size_m);
  if (carve && !*carve) v += " no carving";
  return v;
}

void StudyGrid::validate() const {
  if (methods.empty()) throw OptionError("methods", "list at least one method");
  for (const auto& m : methods) {
    if (m != "polygon" && m != "voxel") throw OptionError("methods", "must be polygon or voxel", m);
  }
  if (hasRepeats(methods)) throw OptionError("methods", "a method is listed twice");
  if (max_depths_m.empty()) throw OptionError("max_depth_m", "list at least one max depth");
  for (double d : max_depths_m) {
    if (!mining::kMaxDepthRange.contains(d)) {
      throw OptionError("max_depth_m", mining::kMaxDepthRange.requirement(), io::formatDouble(d));
    }
  }
  if (hasRepeats(max_depths_m)) {
    throw OptionError("max_depth_m", "a max depth is listed twice", joinNumbers(max_depths_m));
  }
  if (voxel_sizes_m.empty()) throw OptionError("voxel_size_m", "list at least one voxel size");
  for (double v : voxel_sizes_m) {
    if (!std::isfinite(v) || !(v > 0.0) || v > 1.0) {
      throw OptionError("voxel_size_m", "must be in (0, 1] m", io::formatDouble(v));
    }
  }
  if (hasRepeats(voxel_sizes_m)) {
    throw OptionError("voxel_size_m", "a voxel size is listed twice", joinNumbers(voxel_sizes_m));
  }
  if (carve.empty()) throw OptionError("carve", "list true, false or both");
  if (hasRepeats(carve)) throw OptionError("carve", "a value is listed twice");
}

std::vector<RunSetting> StudyGrid::expand(const std::string& dataset) const {
  validate();
  std::vector<RunSetting> runs;
  for (double depth : max_depths_m) {
    for (const auto& method : methods) {
      if (method == "polygon") {
        runs.push_back({dataset, method, depth, std::nullopt, std::nullopt});
        continue;
      }
      for (double size : voxel_sizes_m) {
        for (bool c : carve) runs.push_back({dataset, method, depth, size, c});
      }
    }
  }
  return runs;
}

void StudyConfig::validate() const {
  if (datasets.empty()) throw OptionError("datasets", "name at least one dataset");
  std::set<std::string> names;
  for (const StudyDataset& d : datasets) {
    if (!validName(d.name)) {
      throw OptionError("datasets", "a name needs 1-100 letters, digits, '-', '_' or '.'", d.name);
    }
    if (!names.insert(d.name).second) throw OptionError("datasets", "name used twice", d.name);
    const std::string where = "dataset " + d.name;
    if (d.path.empty() == d.preset.empty()) {
      throw OptionError(where, "give exactly one of path and preset");
    }
    if (!d.preset.empty() && !sim::parsePreset(d.preset)) {
      throw OptionError(where, "preset must be tiny, demo or paper", d.preset);
    }
    if (!d.path.empty() && (d.clutter || d.seed || d.homes)) {
      throw OptionError(where, "clutter, seed and homes apply to presets only", d.path.string());
    }
    if (d.clutter && !sim::parseClutterLevel(*d.clutter)) {
      throw OptionError(where, "clutter must be sparse, normal, cluttered or mixed", *d.clutter);
    }
    if (d.homes && *d.homes < 1) {
      throw OptionError(where, "homes must be at least 1", std::to_string(*d.homes));
    }
  }
  grid.validate();
  if (!std::isfinite(target_precision) || target_precision < 0.0 || target_precision > 1.0) {
    throw OptionError("target_precision", "must be in [0, 1]", io::formatDouble(target_precision));
  }
}

std::vector<double> parseNumberList(std::string_view text, const std::string& option) {
  const auto parse = [&](std::string_view item) {
    const std::string s(item);
    try {
      return io::parseDouble(s, {}, 0, option);
    } catch (const DataError&) {
      throw OptionError(option, "malformed number", s);
    }
  };
  std::vector<double> out;
  if (std::count(text.begin(), text.end(), ':') == 2) {
    const auto a = text.find(':');
    const auto b = text.find(':', a + 1);
    const double start = parse(text.substr(0, a));
    const double stop = parse(text.substr(a + 1, b - a - 1));
    const double step = parse(text.substr(b + 1));
    if (!(step > 0.0))
      throw OptionError(option, "a range's step must be positive", std::string(text));
    if (stop < start)
      throw OptionError(option, "a range's stop is below its start", std::string(text));
    const double steps = std::floor((stop - start) / step + 1e-9);
    if (steps >= 1000.0)
      throw OptionError(option, "a range of more than 1000 values", std::string(text));
    for (int i = 0; i <= static_cast<int>(steps); ++i) {
      out.push_back(std::round((start + i * step) * 1e9) / 1e9);
    }
    return out;
  }
  for (const std::string_view item : io::splitCommas(text)) {
    if (item.find_first_not_of(" \t") == std::string_view::npos) {
      throw OptionError(option, "empty item in a list of numbers", std::string(text));
    }
    out.push_back(parse(item));
  }
  return out;
}

StudyConfig readStudyConfig(const std::filesystem::path& file) {
  const std::string text = io::readFile(file);
  if (const io::FlowNesting nesting = io::flowNesting(text, io::kMaxYamlNesting);
      nesting.line_past_limit) {
    throw DataError(file, nesting.line_past_limit,
                    "nested more than " + std::to_string(io::kMaxYamlNesting) + " levels deep");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw DataError(file, static_cast<std::size_t>(e.mark.line + 1), "malformed YAML", e.msg);
  }
  if (const auto duplicate = io::duplicateYamlKey(root)) {
    throw DataError(file, duplicate->line, "key given twice", duplicate->key);
  }
  const YamlReader y{file};
  if (!root.IsMap()) throw DataError(file, 1, "expected a YAML map (datasets:, methods:, ...)");
  const auto base = file.parent_path();
  const auto resolve = [&](const std::string& p) {
    const std::filesystem::path path(p);
    return path.is_absolute() || base.empty() ? path : base / path;
  };
  StudyConfig config;
  bool have_datasets = false;
  std::map<std::string, std::size_t> key_lines;  // for errors of the checks at the end
  for (const auto& item : root) {
    const std::string key = y.key(item.first);
    const YAML::Node& value = item.second;
    key_lines[key] = y.line(item.first);
    if (key == "datasets") {
      have_datasets = true;
      if (!value.IsSequence()) throw DataError(file, y.line(value), "datasets: expected a list");
      for (const auto& entry : value) {
        if (!entry.IsMap()) {
          throw DataError(file, y.line(entry),
                          "datasets: each entry must be a map (name:, path: or preset:, ...)");
        }
        StudyDataset d;
        std::vector<std::string> clutters;
        for (const auto& field : entry) {
          const std::string k = y.key(field.first);
          const YAML::Node& v = field.second;
          if (k == "name") {
            d.name = y.scalar(v, k);
          } else if (k == "path") {
            d.path = resolve(y.scalar(v, k));
          } else if (k == "preset") {
            d.preset = y.scalar(v, k);
          } else if (k == "clutter") {
            for (const auto& c : y.items(v, k)) clutters.push_back(y.scalar(c, k));
          } else if (k == "seed") {
            const auto seed = io::parseInt(y.scalar(v, k), file, y.line(v), k);
            if (seed < 0) throw DataError(file, y.line(v), "seed: must be >= 0", v.Scalar());
            d.seed = static_cast<std::uint64_t>(seed);
          } else if (k == "homes") {
            const auto homes = io::parseInt(y.scalar(v, k), file, y.line(v), k);
            if (homes < 1 || homes > sim::kMaxHomes) {
              throw DataError(file, y.line(v),
                              "homes: must be in [1, " + std::to_string(sim::kMaxHomes) + "]",
                              v.Scalar());
            }
            d.homes = static_cast<int>(homes);
          } else if (k == "mine_config") {
            d.mine_config = resolve(y.scalar(v, k));
          } else {
            throw DataError(file, y.line(v),
                            "unknown dataset key (name, path, preset, clutter, seed, homes, "
                            "mine_config)",
                            k);
          }
        }
        if (d.name.empty()) d.name = d.preset.empty() ? d.path.filename().string() : d.preset;
        if (d.name.empty()) d.name = d.path.parent_path().filename().string();
        if (clutters.empty()) {
          config.datasets.push_back(d);
        } else if (clutters.size() == 1) {
          d.clutter = clutters.front();
          config.datasets.push_back(d);
        } else {
          for (const auto& c : clutters) {
            StudyDataset level = d;
            level.name = d.name + "_" + c;
            level.clutter = c;
            config.datasets.push_back(level);
          }
        }
      }
    } else if (key == "methods") {
      config.grid.methods.clear();
      for (const auto& m : y.items(value, key)) config.grid.methods.push_back(y.scalar(m, key));
    } else if (key == "max_depth_m") {
      config.grid.max_depths_m = y.numbers(value, key);
    } else if (key == "voxel_size_m") {
      config.grid.voxel_sizes_m = y.numbers(value, key);
    } else if (key == "carve") {
      config.grid.carve.clear();
      for (const auto& c : y.items(value, key)) config.grid.carve.push_back(y.boolean(c, key));
    } else if (key == "target_precision") {
      config.target_precision = y.number(value, key);
    } else {
      throw DataError(file, y.line(value),
                      "unknown key (datasets, methods, max_depth_m, voxel_size_m, carve, "
                      "target_precision)",
                      key);
    }
  }
  if (have_datasets && config.datasets.empty()) {
    throw DataError(file, 1, "datasets: the list is empty");
  }
  try {
    if (config.datasets.empty()) {
      // The command line names the dataset: check the rest now, the whole study later.
      StudyConfig probe = config;
      probe.datasets.push_back({"probe", "probe", {}, {}, {}, {}, {}});
      probe.validate();
    } else {
      config.validate();
    }
  } catch (const OptionError& e) {
    const auto it = key_lines.find(e.option());
    throw DataError(file, it == key_lines.end() ? 0 : it->second, e.what());
  }
  return config;
}

std::string comparisonMarkdown(std::span<const RunResult> results, double target_precision) {
  std::ostringstream out;
  out << "# Comparison of the miners\n\n"
      << "Pair metrics against ground truth (see docs/method.md). *Balanced* precision and recall "
         "are macro means over classes; *R@P"
      << fixed(target_precision, 2)
      << "* is the highest recall of any score threshold whose precision reaches "
      << fixed(target_precision, 2)
      << "; time and memory are the wall time and peak resident memory of the mining run "
         "(reading, mining and writing), and vary from run to run.\n";
  for (const auto& [dataset, runs] : byDataset(results)) {
    const Evaluation& first = runs.front()->evaluation;
    out << "\n## " << dataset << "\n\n"
        << first.episodes << " episode" << (first.episodes == 1 ? "" : "s") << ", "
        << first.detections << " detections, " << first.truth_pairs
        << " true cross-frame pairs.\n\n";
    out << "| method | max depth (m) | pairs | precision | recall | F1 | balanced P | balanced R "
           "| AP | R@P"
        << fixed(target_precision, 2)
        << " | B³ F1 | coverage | time (s) | peak MiB | detections/s |\n"
        << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const RunResult* r : runs) {
      const Evaluation& e = r->evaluation;
      out << "| " << r->setting.variant() << " | " << io::formatDouble(r->setting.max_depth_m)
          << " | " << e.pairs << " | " << fixed(e.precision, 3) << " | " << fixed(e.recall, 3)
          << " | " << fixed(e.f1, 3) << " | " << fixed(e.macro_precision, 3) << " | "
          << fixed(e.macro_recall, 3) << " | " << fixed(e.average_precision, 3) << " | "
          << fixed(e.recall_at_precision, 3) << " | " << fixed(e.bcubed_f1, 3) << " | "
          << fixed(e.coverage, 3) << " | " << fixed(r->seconds, 2) << " | "
          << fixed(r->peak_rss_mib, 0) << " | " << fixed(detectionsPerSecond(*r), 0) << " |\n";
    }
    // 3D against 2D: the grid's first voxel variant against polygon matching, per max depth.
    std::vector<std::string> lines;
    for (double depth : depthsOf(runs)) {
      const RunResult* polygon = nullptr;
      const RunResult* voxel = nullptr;
      for (const RunResult* r : runs) {
        if (r->setting.max_depth_m != depth) continue;
        if (r->setting.method == "polygon" && !polygon) polygon = r;
        if (r->setting.method == "voxel" && !voxel) voxel = r;
      }
      if (!polygon || !voxel) continue;
      const Evaluation& v = voxel->evaluation;
      const Evaluation& p = polygon->evaluation;
      std::ostringstream line;
      line << "- at " << io::formatDouble(depth) << " m, " << voxel->setting.variant()
           << " against polygon: precision " << fixed(v.precision, 3) << " vs "
           << fixed(p.precision, 3) << ", recall " << fixed(v.recall, 3) << " vs "
           << fixed(p.recall, 3) << ", balanced precision " << fixed(v.macro_precision, 3) << " vs "
           << fixed(p.macro_precision, 3) << ", R@P" << fixed(target_precision, 2) << " "
           << fixed(v.recall_at_precision, 3) << " vs " << fixed(p.recall_at_precision, 3);
      if (polygon->seconds > 0.0 && polygon->peak_rss_mib > 0.0) {
        line << "; " << fixed(voxel->seconds / polygon->seconds, 2) << "× the time, "
             << fixed(voxel->peak_rss_mib / polygon->peak_rss_mib, 2) << "× the memory";
      }
      lines.push_back(line.str());
    }
    if (!lines.empty()) {
      out << "\n3D against 2D (the grid's first voxel variant):\n\n";
      for (const auto& l : lines) out << l << "\n";
    }
  }
  return out.str();
}

std::string comparisonCsv(std::span<const RunResult> results) {
  // Metric columns: the union of every run's scalar metrics, in first-seen order.
  std::vector<std::string> names;
  for (const RunResult& r : results) {
    for (const auto& [name, value] : scalarMetrics(r.evaluation)) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  std::ostringstream out;
  out << "dataset,method,max_depth_m,voxel_size_m,carve,seconds,peak_rss_mib,detections_per_s,"
         "pairs_file";
  for (const auto& n : names) out << ',' << n;
  out << '\n';
  for (const RunResult& r : results) {
    const RunSetting& s = r.setting;
    out << s.dataset << ',' << s.method << ',' << io::formatDouble(s.max_depth_m) << ','
        << (s.voxel_size_m ? io::formatDouble(*s.voxel_size_m) : "") << ','
        << (s.carve ? (*s.carve ? "true" : "false") : "") << ',' << fixed(r.seconds, 3) << ','
        << fixed(r.peak_rss_mib, 1) << ',' << fixed(detectionsPerSecond(r), 1) << ','
        << r.pairs_file.generic_string();
    const auto metrics = scalarMetrics(r.evaluation);
    for (const auto& n : names) {
      out << ',';
      for (const auto& [name, value] : metrics) {
        if (name == n) out << io::formatDouble(value);
      }
    }
    out << '\n';
  }
  return out.str();
}

std::string comparisonJson(std::span<const RunResult> results, double target_precision) {
  nlohmann::ordered_json j;
  j["target_precision"] = target_precision;
  j["runs"] = nlohmann::ordered_json::array();
  for (const RunResult& r : results) {
    nlohmann::ordered_json run;
    run["id"] = r.setting.id();
    run["dataset"] = r.setting.dataset;
    run["method"] = r.setting.method;
    run["variant"] = r.setting.variant();
    run["max_depth_m"] = r.setting.max_depth_m;
    run["voxel_size_m"] = r.setting.voxel_size_m ? nlohmann::ordered_json(*r.setting.voxel_size_m)
                                                 : nlohmann::ordered_json(nullptr);
    run["carve"] = r.setting.carve ? nlohmann::ordered_json(*r.setting.carve)
                                   : nlohmann::ordered_json(nullptr);
    run["pairs_file"] = r.pairs_file.generic_string();
    run["seconds"] = r.seconds;
    run["peak_rss_mib"] = r.peak_rss_mib;
    run["detections_per_s"] = detectionsPerSecond(r);
    nlohmann::ordered_json metrics;
    for (const auto& [name, value] : scalarMetrics(r.evaluation)) metrics[name] = value;
    run["metrics"] = metrics;
    run["per_class"] = nlohmann::ordered_json::array();
    for (const auto& c : r.evaluation.per_class) {
      run["per_class"].push_back({{"label", c.label},
                                  {"predicted", c.predicted},
                                  {"right", c.right},
                                  {"truth", c.truth},
                                  {"precision", c.precision},
                                  {"recall", c.recall}});
    }
    run["pr_curve"] = nlohmann::ordered_json::array();
    for (const auto& p : r.evaluation.pr_curve) {
      run["pr_curve"].push_back(
          {{"threshold", p.threshold}, {"precision", p.precision}, {"recall", p.recall}});
    }
    j["runs"].push_back(run);
  }
  return j.dump(2) + "\n";
}

std::vector<std::pair<std::string, Chart>> comparisonCharts(std::span<const RunResult> results) {
  std::vector<std::pair<std::string, Chart>> charts;
  for (const auto& [dataset, runs] : byDataset(results)) {
    const std::vector<double> depths = depthsOf(runs);
    for (double depth : depths) {
      std::vector<Series> curves;
      for (const RunResult* r : runs) {
        if (r->setting.max_depth_m != depth || curves.size() == 10) continue;
        curves.push_back(prSeries(r->evaluation, r->setting.variant()));
      }
      charts.emplace_back(
          "pr_" + dataset + "_d" + fixed(depth, 2) + ".png",
          prChart(dataset + ": precision-recall at " + io::formatDouble(depth) + " m",
                  std::move(curves)));
    }
    if (depths.size() < 2) continue;
    const double lo = *std::min_element(depths.begin(), depths.end());
    const double hi = *std::max_element(depths.begin(), depths.end());
    const auto variants = variantsOf(runs);
    struct Metric {
      const char* file;
      const char* title;
      double Evaluation::*value;
    };
    for (const Metric& m : {Metric{"precision", "pair precision", &Evaluation::precision},
                            Metric{"recall", "pair recall", &Evaluation::recall},
                            Metric{"balanced_precision", "balanced (macro) precision",
                                   &Evaluation::macro_precision}}) {
      Chart chart;
      chart.title = dataset + ": " + m.title + " against max depth";
      chart.x_label = "max depth (m)";
      chart.y_label = m.title;
      const double pad = 0.05 * (hi - lo);
      chart.x_min = lo - pad;
      chart.x_max = hi + pad;
      double y_lo = 1.0, y_hi = 0.0;
      for (const auto& variant : variants) {
        if (chart.series.size() == 10) break;
        Series s;
        s.label = variant;
        s.markers = true;
        for (double depth : depths) {
          for (const RunResult* r : runs) {
            if (r->setting.max_depth_m == depth && r->setting.variant() == variant) {
              s.x.push_back(depth);
              s.y.push_back(r->evaluation.*m.value);
              y_lo = std::min(y_lo, s.y.back());
              y_hi = std::max(y_hi, s.y.back());
            }
          }
        }
        chart.series.push_back(std::move(s));
      }
      chart.y_min = std::max(0.0, std::floor(y_lo * 10.0 - 1e-9) / 10.0);
      chart.y_max = std::min(1.0, std::ceil(y_hi * 10.0 + 1e-9) / 10.0);
      if (!(chart.y_min < chart.y_max)) {
        chart.y_min = std::max(0.0, chart.y_max - 0.1);
        if (!(chart.y_min < chart.y_max)) chart.y_max = chart.y_min + 0.1;
      }
      charts.emplace_back(std::string(m.file) + "_vs_depth_" + dataset + ".png", chart);
    }
  }
  return charts;
}

}  // namespace voxmatch::eval
