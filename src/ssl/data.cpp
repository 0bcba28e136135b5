#include "voxmatch/ssl/data.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/crops.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::ssl {
namespace fs = std::filesystem;

void SplitOptions::validate() const {
  if (!std::isfinite(test_fraction) || test_fraction <= 0.0 || test_fraction >= 1.0) {
    throw OptionError("test_fraction", "must be in (0, 1)", io::formatDouble(test_fraction));
  }
}

std::vector<std::int64_t> CropSet::indices(bool train) const {
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].train == train) out.push_back(static_cast<std::int64_t>(i));
  }
  return out;
}

CropSet loadCropSet(const io::Dataset& dataset, const fs::path& crop_root, int image_size,
                    const SplitOptions& split) {
  split.validate();
  if (image_size < 8 || image_size > 256) {
    throw OptionError("image_size", "must be 8-256 px", std::to_string(image_size));
  }
  const std::size_t sessions = dataset.episodes.size();
  if (sessions < 2) {
    throw DataError(crop_root, 0, "need at least two sessions: some to train on, some to test on",
                    std::to_string(sessions));
  }
  // Sessions in name order; the last ones are held out.
  std::vector<std::size_t> order(sessions);
  for (std::size_t i = 0; i < sessions; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return dataset.episodes[a].id() < dataset.episodes[b].id();
  });
  const auto test = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::ceil(split.test_fraction * static_cast<double>(sessions))), 1,
      sessions - 1);
  std::vector<bool> is_train(sessions, true);
  for (std::size_t k = sessions - test; k < sessions; ++k) is_train[order[k]] = false;

  CropSet set;
  set.image_size = image_size;
  set.test_sessions = test;
  std::vector<fs::path> folders;
  for (const Episode& e : dataset.episodes) {
    set.episodes.push_back(e.id());
    folders.push_back(crop_root / e.id());
  }
  const io::CropIndex index = io::CropIndex::scan(dataset.episodes, folders);
  std::set<std::string> class_names;
  struct Pending {
    CropItem item;
    std::string label;
    fs::path file;
  };
  std::vector<Pending> pending;
  for (std::size_t e = 0; e < sessions; ++e) {
    const auto& objects =
        e < dataset.objects.size() ? dataset.objects[e] : std::map<ObjectId, io::ObjectTruth>{};
    for (const Detection& d : dataset.episodes[e].detections()) {
      const auto path = index.path(e, d.id);
      if (!path) continue;
      Pending p{{e, d.id, d.object_id, -1, is_train[e]}, {}, crop_root / *path};
      if (d.object_id && *d.object_id == kFalsePositiveObject) {
        p.label.clear();
      } else if (d.object_id && !objects.empty()) {
        const auto it = objects.find(*d.object_id);
        p.label = it != objects.end() ? it->second.label : d.label;
      } else {
        p.label = d.label;
      }
      if (!p.label.empty()) class_names.insert(p.label);
      pending.push_back(std::move(p));
    }
  }
  if (pending.empty()) {
    throw DataError(crop_root, 0, "no crops found (CROP_ROOT/EPISODE/crops/ID.png)");
  }
  set.classes.assign(class_names.begin(), class_names.end());
  set.images = torch::empty({static_cast<std::int64_t>(pending.size()), 3, image_size, image_size},
                            torch::kUInt8);
  auto images = set.images.accessor<std::uint8_t, 4>();
  for (std::size_t i = 0; i < pending.size(); ++i) {
    Pending& p = pending[i];
    if (!p.label.empty()) {
      p.item.label = static_cast<int>(
          std::lower_bound(set.classes.begin(), set.classes.end(), p.label) - set.classes.begin());
    }
    const Image crop = io::readImage(p.file, 3);
    const Image sized = io::cutCrop(
        crop, Box{0, 0, static_cast<double>(crop.width), static_cast<double>(crop.height)},
        image_size);
    for (int y = 0; y < image_size; ++y) {
      for (int x = 0; x < image_size; ++x) {
        for (int c = 0; c < 3; ++c)
          images[static_cast<std::int64_t>(i)][c][y][x] = sized.at(x, y, c);
      }
    }
    set.items.push_back(p.item);
  }
  return set;
}

PositiveLists readPositives(const fs::path& file, const io::Dataset& dataset,
                            const CropSet& crops) {
  std::map<std::string, std::size_t> episode_of;
  for (std::size_t e = 0; e < dataset.episodes.size(); ++e)
    episode_of[dataset.episodes[e].id()] = e;
  std::vector<std::set<DetectionId>> known(dataset.episodes.size());
  for (std::size_t e = 0; e < dataset.episodes.size(); ++e) {
    for (const Detection& d : dataset.episodes[e].detections()) known[e].insert(d.id);
  }
  std::map<std::pair<std::size_t, DetectionId>, std::int64_t> item_of;
  for (std::size_t i = 0; i < crops.items.size(); ++i) {
    item_of[{crops.items[i].episode, crops.items[i].detection}] = static_cast<std::int64_t>(i);
  }
  PositiveLists lists(crops.items.size());
  for (const io::TextLine& line : io::readTextLines(file)) {
    nlohmann::json row;
    try {
      row = nlohmann::json::parse(line.text);
    } catch (const nlohmann::json::exception& e) {
      throw DataError(file, line.number, "malformed JSON line", e.what());
    }
    try {
      const std::string episode = row.at("episode").get<std::string>();
      const auto e = episode_of.find(episode);
      if (e == episode_of.end()) throw DataError(file, line.number, "unknown episode", episode);
      const auto detection = [&](const nlohmann::json& j) {
        const DetectionId id(j.at("detection").get<std::int64_t>());
        if (known[e->second].count(id) == 0) {
          throw DataError(file, line.number, "unknown detection of " + episode,
                          std::to_string(id.value()));
        }
        return id;
      };
      const DetectionId anchor = detection(row);
      const auto a = item_of.find({e->second, anchor});
      for (const nlohmann::json& p : row.at("positives")) {
        const DetectionId other = detection(p);
        const auto b = item_of.find({e->second, other});
        if (a != item_of.end() && b != item_of.end()) {
          lists[static_cast<std::size_t>(a->second)].push_back(b->second);
        }
      }
    } catch (const nlohmann::json::exception& ex) {
      throw DataError(file, line.number, "expected episode, detection and positives", ex.what());
    }
  }
  for (auto& list : lists) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return lists;
}

PositiveLists truthPositives(const CropSet& crops) {
  std::map<std::pair<std::size_t, ObjectId>, std::vector<std::int64_t>> by_object;
  for (std::size_t i = 0; i < crops.items.size(); ++i) {
    const CropItem& item = crops.items[i];
    if (!item.object) {
      throw DataError("detections.csv", 0, "positives truth: the dataset has no object ids");
    }
    if (*item.object == kFalsePositiveObject) continue;
    by_object[{item.episode, *item.object}].push_back(static_cast<std::int64_t>(i));
  }
  PositiveLists lists(crops.items.size());
  for (const auto& [key, members] : by_object) {
    for (const std::int64_t i : members) {
      for (const std::int64_t j : members) {
        if (i != j) lists[static_cast<std::size_t>(i)].push_back(j);
      }
    }
  }
  return lists;
}

torch::Tensor toFloat(const torch::Tensor& images_uint8) {
  return images_uint8.to(torch::kFloat32).div_(255.0);
}

}  // namespace voxmatch::ssl
