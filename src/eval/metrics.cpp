#include "voxmatch/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include "voxmatch/core/error.hpp"
#include "voxmatch/dist/cluster.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/miner.hpp"

namespace voxmatch::eval {
namespace {

double choose2(std::size_t n) {
  return 0.5 * static_cast<double>(n) * (static_cast<double>(n) - 1.0);
}

double ratio(double a, double b) { return b > 0.0 ? a / b : 0.0; }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Cross-frame pairs among detections, given each one's key (object, or < 0 for none) and
// frame: C(n, 2) per object minus the pairs within a frame.
double crossFramePairs(const std::vector<std::int64_t>& key, const std::vector<std::size_t>& frame,
                       const std::vector<bool>& include) {
  std::map<std::int64_t, std::map<std::size_t, std::size_t>> counts;
  for (std::size_t k = 0; k < key.size(); ++k) {
    if (key[k] >= 0 && include[k]) ++counts[key[k]][frame[k]];
  }
  double total = 0.0;
  for (const auto& [object, per_frame] : counts) {
    std::size_t n = 0;
    for (const auto& [f, c] : per_frame) {
      n += c;
      total -= choose2(c);
    }
    total += choose2(n);
  }
  return total;
}

}  // namespace

void EvaluationOptions::validate() const {
  if (!mining::kMaxDepthRange.contains(max_depth_m)) {
    throw OptionError("max_depth_m", mining::kMaxDepthRange.requirement(),
                      io::formatDouble(max_depth_m));
  }
  if (curve_points < 2 || curve_points > 10000) {
    throw OptionError("curve_points", "must be in [2, 10000]", std::to_string(curve_points));
  }
  if (!std::isfinite(target_precision) || target_precision < 0.0 || target_precision > 1.0) {
    throw OptionError("target_precision", "must be in [0, 1]", io::formatDouble(target_precision));
  }
}

EvaluationTally tallyEpisode(const Episode& episode, std::span<const mining::Pair> pairs,
                             const std::map<ObjectId, io::ObjectTruth>& objects,
                             const EvaluationOptions& options) {
  if (!episode.hasGroundTruth()) {
    throw std::invalid_argument("episode " + episode.id() + " has no ground truth (object_id)");
  }
  EvaluationTally t;
  t.has_objects = !objects.empty();
  const auto& dets = episode.detections();
  const std::size_t n = dets.size();
  t.detections = n;
  std::unordered_map<DetectionId, std::size_t> index;
  std::vector<std::int64_t> object(n);
  std::vector<std::size_t> frame(n);
  std::vector<Eigen::Vector3d> eye(n);
  for (std::size_t k = 0; k < n; ++k) {
    index.emplace(dets[k].id, k);
    object[k] = dets[k].object_id->value();
    frame[k] = *episode.frameIndex(dets[k].frame_id);
    eye[k] = episode.worldFromCamera(episode.frames()[frame[k]]).translation();
  }
  const std::vector<bool> all(n, true);
  t.truth_pairs = crossFramePairs(object, frame, all);
  std::vector<bool> reachable(n, false);
  if (t.has_objects) {
    for (std::size_t k = 0; k < n; ++k) {
      const auto it = objects.find(ObjectId(object[k]));
      reachable[k] = object[k] >= 0 && it != objects.end() &&
                     (it->second.center - eye[k]).head<2>().norm() <= options.max_depth_m;
    }
    t.reachable_truth = crossFramePairs(object, frame, reachable);
  }
  // True positives per detection, for per-class recall: same object, other frames.
  std::map<std::int64_t, std::size_t> per_object;
  std::map<std::pair<std::int64_t, std::size_t>, std::size_t> per_object_frame;
  for (std::size_t k = 0; k < n; ++k) {
    if (object[k] < 0) continue;
    ++per_object[object[k]];
    ++per_object_frame[{object[k], frame[k]}];
  }
  for (std::size_t k = 0; k < n; ++k) {
    ClassMetrics& c = t.classes[dets[k].label];
    c.label = dets[k].label;
    if (object[k] >= 0) c.truth += per_object[object[k]] - per_object_frame[{object[k], frame[k]}];
  }
  // Predictions.
  std::vector<std::size_t> count(n, 0), right_count(n, 0);
  for (const mining::Pair& p : pairs) {
    const auto ia = index.find(p.anchor);
    const auto ib = index.find(p.positive);
    if (ia == index.end() || ib == index.end()) {
      throw std::invalid_argument("pair names a detection not in episode " + episode.id());
    }
    const std::size_t a = ia->second;
    const std::size_t b = ib->second;
    const bool right = object[a] >= 0 && object[a] == object[b];
    ++t.pairs;
    t.ranked.emplace_back(p.score, right);
    ++count[a];
    ++count[b];
    if (dets[a].label == dets[b].label) ++t.pure;
    for (const std::size_t k : {a, b}) {
      ClassMetrics& c = t.classes[dets[k].label];
      ++c.predicted;
      if (right) ++c.right;
    }
    if (!right) continue;
    ++t.right_pairs;
    ++right_count[a];
    ++right_count[b];
    if (reachable[a] && reachable[b]) ++t.reachable_right;
    t.gaps.push_back(
        static_cast<double>(frame[a] > frame[b] ? frame[a] - frame[b] : frame[b] - frame[a]));
    if (t.has_objects) {
      const auto it = objects.find(ObjectId(object[a]));
      if (it != objects.end()) {
        const Eigen::Vector3d da = (it->second.center - eye[a]).normalized();
        const Eigen::Vector3d db = (it->second.center - eye[b]).normalized();
        t.angles.push_back(std::acos(std::clamp(da.dot(db), -1.0, 1.0)) * 180.0 / std::numbers::pi);
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] == 0) continue;
    ++t.anchors;
    t.anchor_precision_sum += static_cast<double>(right_count[k]) / static_cast<double>(count[k]);
    if (right_count[k] > 0) ++t.covered_right;
  }
  // Groups against objects (false positives, and unlabelled, each alone).
  const auto group = mining::groupDetections(episode, pairs);
  std::map<std::size_t, std::size_t> group_size;
  std::map<std::int64_t, std::size_t> truth_size;
  std::map<std::pair<std::size_t, std::int64_t>, std::size_t> both;
  std::vector<std::int64_t> truth_key(n);
  for (std::size_t k = 0; k < n; ++k) {
    truth_key[k] = object[k] >= 0 ? object[k] : -static_cast<std::int64_t>(k) - 1;
    ++group_size[group[k]];
    ++truth_size[truth_key[k]];
    ++both[{group[k], truth_key[k]}];
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double shared = static_cast<double>(both[{group[k], truth_key[k]}]);
    t.bcubed_p += shared / static_cast<double>(group_size[group[k]]);
    t.bcubed_r += shared / static_cast<double>(truth_size[truth_key[k]]);
  }
  for (const auto& [key, c] : both) t.fm_tp += choose2(c);
  for (const auto& [key, c] : group_size) t.fm_p += choose2(c);
  for (const auto& [key, c] : truth_size) t.fm_q += choose2(c);
  return t;
}

Evaluation combineTallies(std::span<const EvaluationTally> tallies, const std::string& method,
                          const EvaluationOptions& options) {
  options.validate();
  Evaluation ev;
  ev.method = method;
  ev.episodes = tallies.size();
  const bool have_objects =
      std::all_of(tallies.begin(), tallies.end(), [](const auto& t) { return t.has_objects; });
  std::map<std::string, ClassMetrics> classes;
  std::vector<std::pair<double, bool>> ranked;
  std::vector<double> angles;
  std::vector<double> gaps;
  double reachable_truth = 0.0;
  std::size_t reachable_right = 0;
  double truth_pairs = 0.0;
  std::size_t pure = 0;
  double anchor_precision_sum = 0.0;
  std::size_t anchors = 0, covered_right = 0;
  double bcubed_p = 0.0, bcubed_r = 0.0;
  double fm_tp = 0.0, fm_p = 0.0, fm_q = 0.0;
  for (const EvaluationTally& t : tallies) {
    ev.detections += t.detections;
    ev.pairs += t.pairs;
    ev.right_pairs += t.right_pairs;
    truth_pairs += t.truth_pairs;
    reachable_truth += t.reachable_truth;
    reachable_right += t.reachable_right;
    pure += t.pure;
    anchor_precision_sum += t.anchor_precision_sum;
    anchors += t.anchors;
    covered_right += t.covered_right;
    bcubed_p += t.bcubed_p;
    bcubed_r += t.bcubed_r;
    fm_tp += t.fm_tp;
    fm_p += t.fm_p;
    fm_q += t.fm_q;
    for (const auto& [label, c] : t.classes) {
      ClassMetrics& sum = classes[label];
      sum.label = label;
      sum.predicted += c.predicted;
      sum.right += c.right;
      sum.truth += c.truth;
    }
    ranked.insert(ranked.end(), t.ranked.begin(), t.ranked.end());
    gaps.insert(gaps.end(), t.gaps.begin(), t.gaps.end());
    if (have_objects) angles.insert(angles.end(), t.angles.begin(), t.angles.end());
  }

  ev.truth_pairs = static_cast<std::size_t>(truth_pairs);
  ev.precision = ratio(static_cast<double>(ev.right_pairs), static_cast<double>(ev.pairs));
  ev.recall = ratio(static_cast<double>(ev.right_pairs), truth_pairs);
  ev.f1 = ratio(2.0 * ev.precision * ev.recall, ev.precision + ev.recall);
  if (have_objects) {
    ev.reachable_truth_pairs = static_cast<std::size_t>(reachable_truth);
    ev.reachable_recall = ratio(static_cast<double>(reachable_right), reachable_truth);
  }
  ev.anchor_precision = ratio(anchor_precision_sum, static_cast<double>(anchors));
  ev.coverage = ratio(static_cast<double>(anchors), static_cast<double>(ev.detections));
  ev.right_coverage = ratio(static_cast<double>(covered_right), static_cast<double>(ev.detections));
  ev.class_purity = ratio(static_cast<double>(pure), static_cast<double>(ev.pairs));
  double precision_sum = 0.0, recall_sum = 0.0;
  std::size_t with_predictions = 0, with_truth = 0;
  for (auto& [label, c] : classes) {
    c.precision = ratio(static_cast<double>(c.right), static_cast<double>(c.predicted));
    c.recall = ratio(static_cast<double>(c.right), static_cast<double>(c.truth));
    if (c.predicted > 0) {
      precision_sum += c.precision;
      ++with_predictions;
    }
    if (c.truth > 0) {
      recall_sum += c.recall;
      ++with_truth;
    }
    ev.per_class.push_back(c);
  }
  ev.macro_precision = ratio(precision_sum, static_cast<double>(with_predictions));
  ev.macro_recall = ratio(recall_sum, static_cast<double>(with_truth));
  ev.bcubed_precision = ratio(bcubed_p, static_cast<double>(ev.detections));
  ev.bcubed_recall = ratio(bcubed_r, static_cast<double>(ev.detections));
  ev.bcubed_f1 =
      ratio(2.0 * ev.bcubed_precision * ev.bcubed_recall, ev.bcubed_precision + ev.bcubed_recall);
  ev.fowlkes_mallows = ratio(fm_tp, std::sqrt(fm_p * fm_q));

  // Precision–recall over the score: one point per distinct threshold.
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<CurvePoint> curve;
  std::size_t right = 0;
  double previous_recall = 0.0;
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    if (ranked[i].second) ++right;
    if (i + 1 < ranked.size() && ranked[i + 1].first == ranked[i].first) continue;
    CurvePoint point{ranked[i].first, static_cast<double>(right) / static_cast<double>(i + 1),
                     ratio(static_cast<double>(right), truth_pairs)};
    ev.average_precision += (point.recall - previous_recall) * point.precision;
    if (point.precision >= options.target_precision) {
      ev.recall_at_precision = std::max(ev.recall_at_precision, point.recall);
    }
    previous_recall = point.recall;
    curve.push_back(point);
  }
  const auto keep = static_cast<std::size_t>(options.curve_points);
  if (curve.size() <= keep) {
    ev.pr_curve = curve;
  } else {
    for (std::size_t k = 0; k < keep; ++k)
      ev.pr_curve.push_back(curve[k * (curve.size() - 1) / (keep - 1)]);
  }
  if (!gaps.empty()) ev.median_frame_gap = median(gaps);
  if (!angles.empty()) ev.median_view_angle_deg = median(angles);
  return ev;
}

Evaluation evaluate(std::span<const Episode> episodes, const mining::PairSet& pairs,
                    std::span<const std::map<ObjectId, io::ObjectTruth>> objects,
                    const EvaluationOptions& options) {
  options.validate();
  static const std::map<ObjectId, io::ObjectTruth> kNone;
  const bool have_objects =
      objects.size() == episodes.size() &&
      std::all_of(objects.begin(), objects.end(), [](const auto& m) { return !m.empty(); });
  std::vector<EvaluationTally> tallies;
  tallies.reserve(episodes.size());
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    tallies.push_back(tallyEpisode(episodes[e], mining::pairsOfEpisode(pairs, e),
                                   have_objects ? objects[e] : kNone, options));
  }
  return combineTallies(tallies, pairs.method, options);
}

std::string packTally(const EvaluationTally& t) {
  dist::Packer p;
  for (const std::size_t v : {t.detections, t.pairs, t.right_pairs, t.reachable_right, t.pure,
                              t.anchors, t.covered_right}) {
    p.u64(v);
  }
  p.u64(t.has_objects ? 1 : 0);
  for (const double v : {t.truth_pairs, t.reachable_truth, t.anchor_precision_sum, t.bcubed_p,
                         t.bcubed_r, t.fm_tp, t.fm_p, t.fm_q}) {
    p.f64(v);
  }
  p.u64(t.classes.size());
  for (const auto& [label, c] : t.classes) {
    p.str(label);
    p.u64(c.predicted);
    p.u64(c.right);
    p.u64(c.truth);
  }
  p.u64(t.ranked.size());
  for (const auto& [score, right] : t.ranked) {
    p.f64(score);
    p.u64(right ? 1 : 0);
  }
  for (const std::vector<double>* v : {&t.gaps, &t.angles}) {
    p.u64(v->size());
    for (const double x : *v) p.f64(x);
  }
  return p.take();
}

EvaluationTally unpackTally(std::string_view bytes) {
  dist::Unpacker u(bytes);
  EvaluationTally t;
  for (std::size_t* v : {&t.detections, &t.pairs, &t.right_pairs, &t.reachable_right, &t.pure,
                         &t.anchors, &t.covered_right}) {
    *v = u.u64();
  }
  t.has_objects = u.u64() != 0;
  for (double* v : {&t.truth_pairs, &t.reachable_truth, &t.anchor_precision_sum, &t.bcubed_p,
                    &t.bcubed_r, &t.fm_tp, &t.fm_p, &t.fm_q}) {
    *v = u.f64();
  }
  const std::uint64_t classes = u.u64();
  for (std::uint64_t k = 0; k < classes; ++k) {
    ClassMetrics c;
    c.label = u.str();
    c.predicted = u.u64();
    c.right = u.u64();
    c.truth = u.u64();
    t.classes.emplace(c.label, c);
  }
  const std::uint64_t ranked = u.u64();
  for (std::uint64_t k = 0; k < ranked; ++k) {
    const double score = u.f64();
    t.ranked.emplace_back(score, u.u64() != 0);
  }
  for (std::vector<double>* v : {&t.gaps, &t.angles}) {
    const std::uint64_t n = u.u64();
    for (std::uint64_t k = 0; k < n; ++k) v->push_back(u.f64());
  }
  return t;
}

std::vector<std::pair<std::string, double>> scalarMetrics(const Evaluation& e) {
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
      {"average_precision", e.average_precision},
      {"recall_at_precision", e.recall_at_precision}};
  m.insert(m.end(), rest.begin(), rest.end());
  if (e.median_view_angle_deg) m.emplace_back("median_view_angle_deg", *e.median_view_angle_deg);
  if (e.median_frame_gap) m.emplace_back("median_frame_gap", *e.median_frame_gap);
  return m;
}

}  // namespace voxmatch::eval
