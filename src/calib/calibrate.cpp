#include "voxmatch/calib/calibrate.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace voxmatch::calib {
namespace {

nlohmann::json orNull(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

// An axis value in degrees or cm, signed (a change) or not (a 1σ); "-" when there is none.
std::string formatAxis(std::size_t i, const std::optional<double>& v, bool sign = true) {
  if (!v) return "-";
  char text[32];
  const char* format = i < 3 ? (sign ? "%+.3f deg" : "%.3f deg") : (sign ? "%+.2f cm" : "%.2f cm");
  std::snprintf(text, sizeof(text), format, i < 3 ? *v : *v * 100.0);
  return text;
}

}  // namespace

mining::VoxelMinerOptions associationVoxelOptions(mining::VoxelMinerOptions base) {
  base.min_score = kAssociationMinScore;
  base.carve = true;
  base.contact_margin_m = 0.05;
  base.height_agreement_power = 0.0;
  base.position_agreement_sigma_m = 0.0;
  base.label_mismatch_factor = 1.0;
  base.frame_exclusivity_power = 0.0;
  base.neighbourhood_agreement_power = 0.0;
  base.completion_weight = 0.0;
  return base;
}

void CalibrationOptions::validate() const {
  if (rounds < 1) throw OptionError("rounds", "must be >= 1", std::to_string(rounds));
  if (!std::isfinite(converged_deg) || converged_deg < 0.0) {
    throw OptionError("converged_deg", "must be >= 0", io::formatDouble(converged_deg));
  }
  if (!std::isfinite(converged_m) || converged_m < 0.0) {
    throw OptionError("converged_m", "must be >= 0", io::formatDouble(converged_m));
  }
  if (threads < 0) {
    throw OptionError("threads", "must be >= 0 (0: every core)", std::to_string(threads));
  }
  refiner.validate();
  check.validate();
}

std::vector<Episode> withMounting(std::span<const Episode> episodes,
                                  const Eigen::Isometry3d& body_from_camera) {
  std::vector<Episode> out;
  out.reserve(episodes.size());
  for (const Episode& e : episodes) {
    Camera c = e.camera();
    c.body_from_camera = body_from_camera;
    out.emplace_back(e.id(), c, e.frames(), e.detections());
  }
  return out;
}

std::optional<std::size_t> firstCameraMismatch(std::span<const Episode> episodes) {
  for (std::size_t i = 1; i < episodes.size(); ++i) {
    const Camera& first = episodes.front().camera();
    if (!episodes[i].camera().body_from_camera.isApprox(first.body_from_camera, 1e-12) ||
        !episodes[i].camera().K.isApprox(first.K, 1e-12)) {
      return i;
    }
  }
  return std::nullopt;
}

std::vector<std::vector<std::size_t>> mineGroups(std::span<const Episode> episodes,
                                                 const mining::Miner& miner,
                                                 const CalibrationOptions& options,
                                                 const Eigen::Isometry3d& body_from_camera) {
  const std::vector<Episode> mined_with = withMounting(episodes, body_from_camera);
  mining::MiningRun run;
  run.threads = options.threads;
  run.max_memory_bytes = options.max_memory_bytes;
  const mining::PairSet pairs = mining::mineDataset(miner, mined_with, run).pairs;
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    groups.push_back(mining::groupDetections(episodes[e], mining::pairsOfEpisode(pairs, e)));
  }
  return groups;
}

CalibrationReport calibrate(std::span<const Episode> episodes, const mining::Miner& miner,
                            const CalibrationOptions& options, const CalibrationProgress& progress,
                            const RoundGroups& round_groups) {
  options.validate();
  if (episodes.empty()) throw std::invalid_argument("calibrate: no episodes");
  if (const auto other = firstCameraMismatch(episodes)) {
    throw DataError(episodes[*other].id(), 0,
                    "every episode must share one camera to be calibrated together",
                    episodes[*other].id());
  }
  const Camera& camera = episodes.front().camera();
  const auto say = [&](int round, const std::string& what) {
    if (progress) progress(round + 1, what);
  };
  CalibrationReport report;
  RefinerOptions refiner = options.refiner;
  refiner.threads = options.threads;
  Eigen::Isometry3d current = camera.body_from_camera;
  for (int round = 0; round < options.rounds; ++round) {
    say(round, "mining");
    std::vector<std::vector<std::size_t>> groups =
        round_groups ? round_groups(current) : mineGroups(episodes, miner, options, current);
    if (groups.size() != episodes.size()) {
      throw std::invalid_argument("calibrate: the round's groups do not match the episodes");
    }
    say(round, "refining");
    std::vector<Associations> associations;
    for (std::size_t e = 0; e < episodes.size(); ++e) {
      associations.push_back({&episodes[e], std::move(groups[e])});
    }
    // From the previous round's estimate (the nominal stays the logged extrinsic). The
    // leave-one-out solves only in the round that can be the last; a round that settles
    // earlier is refined again with them (the same estimate: the refinement is deterministic).
    const std::optional<Eigen::Isometry3d> start =
        round == 0 ? std::nullopt : std::optional<Eigen::Isometry3d>(current);
    RefinerOptions this_round = refiner;
    this_round.jackknife = refiner.jackknife && round + 1 == options.rounds;
    report.refinement = refineExtrinsic(associations, this_round, start);
    ++report.rounds;
    if (!report.refinement.ok()) {
      say(round, "no estimate");
      break;
    }
    const RefinementResult& r = report.refinement;
    const double moved_deg = rotationDeltaBody(current, r.refined).norm() * 180 / M_PI;
    const double moved_m = (r.refined.translation() - current.translation()).norm();
    if (progress) {
      std::ostringstream moved;
      moved << std::fixed << std::setprecision(3) << moved_deg << " deg, " << std::setprecision(1)
            << moved_m * 1000 << " mm";
      say(round, "the estimate moved " + moved.str());
    }
    current = r.refined;
    if (moved_deg < options.converged_deg && moved_m < options.converged_m) {
      if (refiner.jackknife && !this_round.jackknife) {
        report.refinement = refineExtrinsic(associations, refiner, start);
      }
      break;
    }
  }
  report.check = checkCalibration(report.refinement, options.check);
  return report;
}

std::string reportJson(const CalibrationReport& report, const CalibrationOptions& options,
                       const ReportContext& context) {
  const RefinementResult& result = report.refinement;
  const RefinerOptions& refiner = options.refiner;
  const CheckResult& check = report.check;
  nlohmann::json j;
  j["dataset"] = context.dataset;
  j["method"] = context.method;
  j["estimate"] = result.ok();
  if (!result.ok()) j["failure"] = result.failure;
  j["landmarks"] = result.landmarks;
  j["observations"] = result.observations;
  j["box_model"] = !refiner.floor_residual                  ? "centre"
                   : refiner.box_model == BoxModel::kCuboid ? "cuboid"
                                                            : "cylinder";
  j["residual_blocks"] = result.residual_blocks;
  // The robust loss per box edge (cuboid model) or per residual block.
  j["loss_per"] = refiner.lossPerEdge() ? "edge" : "block";
  j["rounds"] = report.rounds;
  j["solver_iterations"] = result.iterations;
  j["converged"] = result.converged;
  j["covariance"] = result.covariance_ok;
  j["rms_before_px"] = result.rms_before_px;
  j["rms_after_px"] = result.rms_after_px;
  j["guided_rounds"] = result.guided_rounds;
  j["near_border_views"] = result.near_border_views;
  j["disagreeing_views"] = result.disagreeing_views;
  j["drift_knots"] = result.drift_knots;
  j["max_drift_m"] = result.max_drift_m;
  j["max_drift_deg"] = result.max_drift_deg;
  j["axes"] = nlohmann::json::array();
  for (std::size_t i = 0; i < 6; ++i) {
    nlohmann::json axis{{"axis", kAxisNames[i]},
                        {"unit", i < 3 ? "deg" : "m"},
                        {"held", result.held[i]},
                        {"status", toString(check.axes[i])}};
    axis["delta"] = orNull(result.delta[i]);
    axis["sigma"] = orNull(result.sigma[i]);
    axis["sigma_formal"] = orNull(result.sigma_formal[i]);
    axis["sigma_jackknife"] = orNull(result.sigma_jackknife[i]);
    j["axes"].push_back(axis);
  }
  // Each object: which detections, where, how well it fits, and its pull on each axis.
  j["landmark_details"] = nlohmann::json::array();
  for (const LandmarkReport& l : result.landmark_reports) {
    nlohmann::json detections = nlohmann::json::array();
    for (const DetectionId d : l.detections) detections.push_back(d.value());
    nlohmann::json pull;
    for (std::size_t i = 0; i < 6; ++i) pull[kAxisNames[i]] = orNull(l.pull[i]);
    j["landmark_details"].push_back(
        {{"episode", l.episode_id},
         {"detections", detections},
         {"centre_world", {l.centre_world.x(), l.centre_world.y(), l.centre_world.z()}},
         {"rms_px", l.rms_px},
         {"pull", pull}});
  }
  const Eigen::Quaterniond q(result.refined.linear());
  j["body_from_camera"] = {{"translation",
                            {result.refined.translation().x(), result.refined.translation().y(),
                             result.refined.translation().z()}},
                           {"quaternion", {q.x(), q.y(), q.z(), q.w()}}};
  if (context.with_check) {
    j["verdict"] = toString(check.verdict);
    j["reason"] = check.reason;
    j["tolerance_deg"] = options.check.tolerance_deg;
    j["tolerance_m"] = options.check.tolerance_m;
  }
  if (context.out) j["out"] = *context.out;
  return j.dump(2) + '\n';
}

std::string reportText(const CalibrationReport& report, const CalibrationOptions& options,
                       const ReportContext& context) {
  const RefinementResult& result = report.refinement;
  const CheckResult& check = report.check;
  std::ostringstream out;
  out << "calibration of " << context.dataset << " from " << context.method
      << " associations: " << result.landmarks << " objects, " << result.observations
      << " observations, " << report.rounds << " round" << (report.rounds == 1 ? "" : "s") << ", "
      << result.iterations << " solver iterations\n";
  if (!result.ok()) {
    out << "no estimate: " << result.failure << "\n";
  } else {
    char line[160];
    std::snprintf(line, sizeof(line),
                  "residual RMS %.2f px with the logged extrinsic, %.2f px refined%s%s\n",
                  result.rms_before_px, result.rms_after_px,
                  result.converged ? "" : " (solver did not converge)",
                  result.covariance_ok ? "" : " (no covariance)");
    out << line;
    if (result.drift_knots > 0) {
      std::snprintf(line, sizeof(line),
                    "trajectory drift model: %zu knots, largest correction %.1f cm, %.2f deg\n",
                    result.drift_knots, result.max_drift_m * 100.0, result.max_drift_deg);
      out << line;
    }
    out << "guided matching: " << result.guided_rounds << " round"
        << (result.guided_rounds == 1 ? "" : "s");
    if (result.near_border_views > 0) {
      out << ", " << result.near_border_views << " views left out near the image border";
    }
    out << "\n";
    if (result.disagreeing_views > 0) {
      out << "verification: " << result.disagreeing_views
          << " views disagreed with their object's fit and were left out\n";
    }
    out << "\n";
    out << "  axis    change from logged      1 sigma  (covariance,  jackknife)     status\n";
    for (std::size_t i = 0; i < 6; ++i) {
      std::snprintf(line, sizeof(line), "  %-6s %19s %12s  %11s  %11s      %s\n", kAxisNames[i],
                    result.held[i] ? "held (unobservable)" : formatAxis(i, result.delta[i]).c_str(),
                    formatAxis(i, result.sigma[i], false).c_str(),
                    formatAxis(i, result.sigma_formal[i], false).c_str(),
                    formatAxis(i, result.sigma_jackknife[i], false).c_str(),
                    toString(check.axes[i]));
      out << line;
    }
    // The object that moves each axis most: what a user looks at first when an axis fails.
    bool header = false;
    for (std::size_t i = 0; i < 6; ++i) {
      const LandmarkReport* most = nullptr;
      for (const LandmarkReport& l : result.landmark_reports) {
        if (l.pull[i] && (most == nullptr || std::abs(*l.pull[i]) > std::abs(*most->pull[i]))) {
          most = &l;
        }
      }
      if (most == nullptr) continue;
      if (!header) {
        out << "\n  largest pull of one object (the estimate less the estimate without it):\n";
        header = true;
      }
      std::snprintf(
          line, sizeof(line), "  %-6s %19s   %s, %zu views from detection %lld\n", kAxisNames[i],
          formatAxis(i, most->pull[i]).c_str(), most->episode_id.c_str(), most->detections.size(),
          static_cast<long long>(most->detections.empty() ? -1 : most->detections.front().value()));
      out << line;
    }
  }
  if (context.with_check) {
    char line[160];
    std::snprintf(line, sizeof(line),
                  "\ncheck (tolerance %.2f deg, %.1f cm): ", options.check.tolerance_deg,
                  options.check.tolerance_m * 100.0);
    out << line << toString(check.verdict) << " - " << check.reason << "\n";
  }
  if (context.out) out << "wrote " << *context.out << "\n";
  return out.str();
}

}  // namespace voxmatch::calib
