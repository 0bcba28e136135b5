#include "voxmatch/io/coco_json.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::io {
namespace {

using nlohmann::json;

std::size_t lineAtByte(const std::string& text, std::size_t byte) {
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(std::min(byte, text.size()));
  return static_cast<std::size_t>(std::count(text.begin(), end, '\n')) + 1;
}

class CocoReader {
 public:
  CocoReader(std::filesystem::path file, const std::vector<Frame>& frames)
      : file_(std::move(file)), frames_(frames) {}

  std::vector<DetectionRecord> read() {
    const std::string text = readFile(file_);
    json root;
    try {
      root = json::parse(text);
    } catch (const json::parse_error& e) {
      throw DataError(file_, lineAtByte(text, e.byte), "malformed JSON", e.what());
    } catch (const json::out_of_range& e) {
      // A number beyond a double's range ("number overflow parsing '1e309'"): the line of the
      // token the message quotes.
      const std::string what = e.what();
      const auto open = what.find('\''), close = what.rfind('\'');
      const std::string token =
          open != std::string::npos && close > open ? what.substr(open + 1, close - open - 1) : "";
      const auto at = token.empty() ? std::string::npos : text.find(token);
      throw DataError(file_, at == std::string::npos ? 0 : lineAtByte(text, at),
                      "number out of range (beyond ±1.8e308)", token);
    }
    if (root.is_array()) {
      // A bare COCO results list: image_id is the frame id.
      for (const Frame& f : frames_) frame_of_image_.emplace(f.id.value(), f.id);
      return readList(root, "results");
    }
    if (!root.is_object()) fail("", "expected a JSON object with images and annotations");
    readImages(member(root, "images", ""));
    if (root.contains("categories")) readCategories(root["categories"]);
    const char* key = root.contains("annotations") ? "annotations" : "results";
    return readList(member(root, key, ""), key);
  }

 private:
  std::vector<DetectionRecord> readList(const json& list, const std::string& key) {
    if (!list.is_array()) fail(key, "expected a list");
    std::vector<DetectionRecord> records;
    records.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      records.push_back(readAnnotation(list[i], key + "[" + std::to_string(i) + "]",
                                       static_cast<std::int64_t>(i)));
    }
    return records;
  }

  [[noreturn]] void fail(const std::string& where, const std::string& message,
                         const std::string& value = {}) const {
    throw DataError(file_, 0, where.empty() ? message : where + ": " + message, value);
  }

  const json& member(const json& object, const char* key, const std::string& where) const {
    if (!object.is_object() || !object.contains(key)) {
      fail(where, std::string("missing field ") + key);
    }
    return object[key];
  }

  double number(const json& object, const char* key, const std::string& where) const {
    const json& value = member(object, key, where);
    if (!value.is_number()) fail(where + "." + key, "expected a number", value.dump());
    const double v = value.get<double>();
    if (!std::isfinite(v)) fail(where + "." + key, "not finite", value.dump());
    return v;
  }

  std::int64_t integer(const json& object, const char* key, const std::string& where) const {
    const json& value = member(object, key, where);
    if (!value.is_number_integer()) fail(where + "." + key, "expected an integer", value.dump());
    // nlohmann keeps integers above 2^63 - 1 unsigned; they would wrap to negatives.
    if (value.is_number_unsigned() &&
        value.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
      fail(where + "." + key, "integer out of range (at most 9223372036854775807)", value.dump());
    }
    return value.get<std::int64_t>();
  }

  void readImages(const json& images) {
    if (!images.is_array()) fail("images", "expected a list");
    std::unordered_map<std::string, FrameId> frame_by_image;
    for (const Frame& f : frames_) {
      if (f.image) frame_by_image.emplace(f.image->generic_string(), f.id);
    }
    for (std::size_t i = 0; i < images.size(); ++i) {
      const std::string where = "images[" + std::to_string(i) + "]";
      const json& image = images[i];
      const std::int64_t id = integer(image, "id", where);
      FrameId frame;
      if (image.contains("frame_id")) {
        frame = FrameId(integer(image, "frame_id", where));
      } else if (image.contains("file_name") && image["file_name"].is_string()) {
        const auto name = image["file_name"].get<std::string>();
        const auto it = frame_by_image.find(name);
        if (it == frame_by_image.end()) fail(where, "file_name matches no frame's image", name);
        frame = it->second;
      } else {
        fail(where, "needs frame_id or a file_name matching frames.csv");
      }
      if (!frame_of_image_.emplace(id, frame).second) {
        fail(where, "duplicate image id", std::to_string(id));
      }
    }
  }

  void readCategories(const json& categories) {
    if (!categories.is_array()) fail("categories", "expected a list");
    for (std::size_t i = 0; i < categories.size(); ++i) {
      const std::string where = "categories[" + std::to_string(i) + "]";
      const std::int64_t id = integer(categories[i], "id", where);
      const json& name = member(categories[i], "name", where);
      if (!name.is_string()) fail(where + ".name", "expected a string", name.dump());
      if (!category_name_.emplace(id, name.get<std::string>()).second) {
        fail(where, "duplicate category id", std::to_string(id));
      }
    }
  }

  DetectionRecord readAnnotation(const json& a, const std::string& where, std::int64_t index) {
    if (!a.is_object()) fail(where, "expected an object", a.dump());
    DetectionRecord record;
    record.location = where;
    Detection& d = record.detection;
    d.id = DetectionId(a.contains("id") ? integer(a, "id", where) : index);
    const std::int64_t image_id = integer(a, "image_id", where);
    const auto frame = frame_of_image_.find(image_id);
    if (frame == frame_of_image_.end()) {
      fail(where + ".image_id", "unknown image id", std::to_string(image_id));
    }
    d.frame_id = frame->second;
    const std::int64_t category = integer(a, "category_id", where);
    if (category_name_.empty()) {
      d.label = std::to_string(category);
    } else {
      const auto name = category_name_.find(category);
      if (name == category_name_.end()) {
        fail(where + ".category_id", "unknown category id", std::to_string(category));
      }
      d.label = name->second;
    }
    const json& bbox = member(a, "bbox", where);
    if (!bbox.is_array() || bbox.size() != 4 ||
        !std::all_of(bbox.begin(), bbox.end(), [](const json& v) { return v.is_number(); })) {
      fail(where + ".bbox", "expected [x, y, width, height]", bbox.dump());
    }
    const double x = bbox[0].get<double>();
    const double y = bbox[1].get<double>();
    const double w = bbox[2].get<double>();
    const double h = bbox[3].get<double>();
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(w) || !std::isfinite(h)) {
      fail(where + ".bbox", "not finite", bbox.dump());
    }
    if (!(w > 0.0) || !(h > 0.0)) {
      fail(where + ".bbox", "width and height must be positive", bbox.dump());
    }
    d.box_px = {x, y, x + w, y + h};
    d.score = number(a, "score", where);
    if (a.contains("object_id")) d.object_id = ObjectId(integer(a, "object_id", where));
    return record;
  }

  std::filesystem::path file_;
  const std::vector<Frame>& frames_;
  std::unordered_map<std::int64_t, FrameId> frame_of_image_;
  std::map<std::int64_t, std::string> category_name_;
};

}  // namespace

std::vector<DetectionRecord> readCocoDetections(const std::filesystem::path& file,
                                                const std::vector<Frame>& frames) {
  return CocoReader(file, frames).read();
}

}  // namespace voxmatch::io
