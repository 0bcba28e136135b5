// voxmatch crops DATASET --out DIR: every detection's crop, cut from the frames' images.

#include <algorithm>
#include <charconv>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/crops.hpp"
#include "voxmatch/io/dataset.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::cli {
namespace {

namespace fs = std::filesystem;

struct CropsArgs {
  fs::path dataset;
  fs::path out;
  io::CropOptions crop;
  std::optional<std::string> contact_sheet;
  int threads = 0;
  bool force = false;
};

constexpr int kSheetColumns = 8;
constexpr std::size_t kSheetMax = 64;

// The crops of one object (EPISODE:OBJECT_ID), in frame order, as one picture.
Image contactSheet(const io::Dataset& dataset, const fs::path& out, const std::string& spec,
                   int size) {
  const auto colon = spec.rfind(':');
  if (colon == std::string::npos) {
    throw OptionError("--contact-sheet", "expected EPISODE:OBJECT_ID", spec);
  }
  const std::string episode_id = spec.substr(0, colon);
  const auto e = std::find_if(dataset.episodes.begin(), dataset.episodes.end(),
                              [&](const Episode& ep) { return ep.id() == episode_id; });
  if (e == dataset.episodes.end()) {
    throw OptionError("--contact-sheet", "no such episode in the dataset", episode_id);
  }
  const std::string id_text = spec.substr(colon + 1);
  std::int64_t id = -1;
  const auto [ptr, err] = std::from_chars(id_text.data(), id_text.data() + id_text.size(), id);
  if (err != std::errc() || ptr != id_text.data() + id_text.size() || id < 0) {
    throw OptionError("--contact-sheet", "OBJECT_ID must be an object id (integer >= 0)", id_text);
  }
  const ObjectId object(id);
  std::vector<const Detection*> views;
  for (const Detection& d : e->detections()) {
    if (d.object_id == object) views.push_back(&d);
  }
  if (views.empty()) {
    throw OptionError("--contact-sheet", "no detection of that object (ground truth needed)", spec);
  }
  std::stable_sort(views.begin(), views.end(), [](const Detection* a, const Detection* b) {
    return a->frame_id < b->frame_id;
  });
  // Spread the tiles over the whole drive when there are more views than tiles.
  std::vector<const Detection*> chosen;
  const std::size_t n = std::min(views.size(), kSheetMax);
  for (std::size_t i = 0; i < n; ++i) chosen.push_back(views[i * views.size() / n]);
  const int columns = std::min<int>(kSheetColumns, static_cast<int>(n));
  const int rows = static_cast<int>((n + kSheetColumns - 1) / kSheetColumns);
  Image sheet(columns * size, rows * size, 3, 255);
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const Image crop = io::readImage(out / io::cropPath(*e, chosen[i]->id), 3);
    const int x0 = static_cast<int>(i % kSheetColumns) * size;
    const int y0 = static_cast<int>(i / kSheetColumns) * size;
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        for (int c = 0; c < 3; ++c) sheet.at(x0 + x, y0 + y, c) = crop.at(x, y, c);
      }
    }
  }
  return sheet;
}

int runCrops(const CropsArgs& args) {
  args.crop.validate();
  if (args.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(args.threads));
  }
  io::requireOutputApart("--out", args.out, {{"the dataset", args.dataset}});
  const io::Dataset dataset = io::loadDataset(args.dataset);
  io::StagedFolder staged(args.out, args.force);
  const io::CropRun run = io::writeDatasetCrops(dataset, staged.path(), args.crop, args.threads);
  if (args.contact_sheet) {
    io::writePng(staged.path() / "contact_sheet.png",
                 contactSheet(dataset, staged.path(), *args.contact_sheet, args.crop.size_px));
  }
  staged.commit();
  std::ostringstream out;
  out << "cut " << run.crops << " crop" << (run.crops == 1 ? "" : "s") << " (" << args.crop.size_px
      << "x" << args.crop.size_px << " px, margin " << io::formatDouble(args.crop.margin)
      << ") from " << run.frames << " frame" << (run.frames == 1 ? "" : "s") << " of "
      << dataset.episodes.size() << " session" << (dataset.episodes.size() == 1 ? "" : "s")
      << " into " << args.out.string() << "/EPISODE/crops/DETECTION_ID.png";
  if (args.contact_sheet) out << " and " << (args.out / "contact_sheet.png").string();
  out << "\nlink them in positives.jsonl: voxmatch mine " << args.dataset.string() << " --crops "
      << args.out.string() << " --out MINED\n";
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerCrops(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<CropsArgs>();
  CLI::App* sub = app.add_subcommand(
      "crops", "Cut every detection's crop from the frames' images (OUT/EPISODE/crops/ID.png)");
  sub->add_option("dataset", args->dataset,
                  "session folder, or folder of session folders, whose frames.csv names images")
      ->required();
  sub->add_option("--out", args->out, "output folder (the crop root)")->required();
  sub->add_option("--size", args->crop.size_px, "crop side, px (8-1024)")->capture_default_str();
  sub->add_option("--margin", args->crop.margin,
                  "context around each box, fraction of its longer side (0-2)")
      ->capture_default_str();
  sub->add_option("--contact-sheet", args->contact_sheet,
                  "EPISODE:OBJECT_ID: also write contact_sheet.png, that object's crops across "
                  "the drive");
  sub->add_option("--threads", args->threads, "worker threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->callback([args, &runner] { runner = [args] { return runCrops(*args); }; });
}

}  // namespace voxmatch::cli
