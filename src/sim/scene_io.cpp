#include "voxmatch/sim/scene_io.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::sim {
namespace {

using io::formatDouble;
using nlohmann::json;

json boxJson(const OrientedBox& b) {
  return {{"center", {json(b.center_xy.x()), json(b.center_xy.y())}},
          {"yaw", json(b.yaw)},
          {"half_extent", {json(b.half_extent.x()), json(b.half_extent.y())}},
          {"z", {json(b.z_min), json(b.z_max)}}};
}

json point(const Eigen::Vector2d& p) { return {json(p.x()), json(p.y())}; }

class SceneReader {
 public:
  explicit SceneReader(std::filesystem::path file) : file_(std::move(file)) {}

  Scene read() {
    const std::string text = io::readFile(file_);
    json root;
    try {
      root = json::parse(text);
    } catch (const json::exception& e) {  // syntax, or a number beyond a double's range
      throw DataError(file_, 0, "malformed JSON", e.what());
    }
    Scene s;
    const json& bounds = at(root, "bounds", "");
    s.bounds = Eigen::AlignedBox2d(vec2(at(bounds, "min", "bounds"), "bounds.min"),
                                   vec2(at(bounds, "max", "bounds"), "bounds.max"));
    s.wall_height_m = num(at(root, "wall_height_m", ""), "wall_height_m");
    for (const json& r : list(root, "rooms")) {
      s.rooms.push_back({static_cast<int>(num(at(r, "id", "rooms"), "rooms.id")),
                         Eigen::AlignedBox2d(vec2(at(r, "min", "rooms"), "rooms.min"),
                                             vec2(at(r, "max", "rooms"), "rooms.max"))});
    }
    for (const json& w : list(root, "walls")) {
      s.walls.push_back({vec2(at(w, "a", "walls"), "walls.a"), vec2(at(w, "b", "walls"), "walls.b"),
                         num(at(w, "thickness", "walls"), "walls.thickness")});
    }
    for (const json& d : list(root, "doorways")) {
      s.doorways.push_back({vec2(at(d, "center", "doorways"), "doorways.center"),
                            vec2(at(d, "along", "doorways"), "doorways.along"),
                            num(at(d, "width", "doorways"), "doorways.width")});
    }
    for (const json& f : list(root, "furniture")) {
      Furniture furniture;
      const std::string type = str(at(f, "type", "furniture"), "furniture.type");
      bool known = false;
      for (const auto t : {FurnitureType::kSofa, FurnitureType::kBed, FurnitureType::kCabinet,
                           FurnitureType::kTable, FurnitureType::kChair}) {
        if (toString(t) == type) {
          furniture.type = t;
          known = true;
        }
      }
      if (!known) throw DataError(file_, 0, "furniture.type: unknown", type);
      furniture.room = static_cast<int>(num(at(f, "room", "furniture"), "furniture.room"));
      furniture.extent = box(at(f, "extent", "furniture"), "furniture.extent");
      for (const json& p : list(f, "parts")) furniture.parts.push_back(box(p, "furniture.parts"));
      s.furniture.push_back(std::move(furniture));
    }
    for (const json& o : list(root, "objects")) {
      SceneObject object;
      object.id = ObjectId(static_cast<std::int64_t>(num(at(o, "id", "objects"), "objects.id")));
      const std::string label = str(at(o, "label", "objects"), "objects.label");
      const auto c = parseObjectClass(label);
      if (!c) throw DataError(file_, 0, "objects.label: unknown class", label);
      object.object_class = *c;
      object.room = static_cast<int>(num(at(o, "room", "objects"), "objects.room"));
      object.group = static_cast<int>(num(at(o, "group", "objects"), "objects.group"));
      object.extent = box(at(o, "extent", "objects"), "objects.extent");
      for (const json& p : list(o, "parts")) object.parts.push_back(box(p, "objects.parts"));
      if (o.contains("appearance")) {
        const json& a = o["appearance"];
        object.appearance = ObjectAppearance{
            str(at(a, "category", "objects.appearance"), "objects.appearance.category"),
            str(at(a, "instance", "objects.appearance"), "objects.appearance.instance")};
      }
      s.objects.push_back(std::move(object));
    }
    for (const json& f : list(root, "false_positive_sites")) {
      FalsePositiveSite site;
      site.id =
          static_cast<int>(num(at(f, "id", "false_positive_sites"), "false_positive_sites.id"));
      const std::string label = str(at(f, "looks_like", "false_positive_sites"), "looks_like");
      const auto c = parseObjectClass(label);
      if (!c) throw DataError(file_, 0, "false_positive_sites.looks_like: unknown class", label);
      site.looks_like = *c;
      site.extent = box(at(f, "extent", "false_positive_sites"), "false_positive_sites.extent");
      s.false_positive_sites.push_back(site);
    }
    return s;
  }

 private:
  const json& at(const json& j, const char* key, const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) {
      throw DataError(file_, 0, (where.empty() ? "" : where + ": ") + "missing field", key);
    }
    return j[key];
  }
  const json& list(const json& j, const char* key) const {
    const json& v = at(j, key, "");
    if (!v.is_array()) throw DataError(file_, 0, std::string(key) + ": expected a list");
    return v;
  }
  double num(const json& v, const std::string& what) const {
    if (!v.is_number()) throw DataError(file_, 0, what + ": expected a number", v.dump());
    return v.get<double>();
  }
  std::string str(const json& v, const std::string& what) const {
    if (!v.is_string()) throw DataError(file_, 0, what + ": expected a string", v.dump());
    return v.get<std::string>();
  }
  Eigen::Vector2d vec2(const json& v, const std::string& what) const {
    if (!v.is_array() || v.size() != 2) {
      throw DataError(file_, 0, what + ": expected [x, y]", v.dump());
    }
    return {num(v[0], what), num(v[1], what)};
  }
  OrientedBox box(const json& v, const std::string& what) const {
    OrientedBox b;
    b.center_xy = vec2(at(v, "center", what), what + ".center");
    b.yaw = num(at(v, "yaw", what), what + ".yaw");
    b.half_extent = vec2(at(v, "half_extent", what), what + ".half_extent");
    const Eigen::Vector2d z = vec2(at(v, "z", what), what + ".z");
    b.z_min = z.x();
    b.z_max = z.y();
    return b;
  }

  std::filesystem::path file_;
};

}  // namespace

std::string formatObjectsCsv(const Scene& scene) {
  std::ostringstream out;
  const bool with_appearance =
      std::any_of(scene.objects.begin(), scene.objects.end(),
                  [](const SceneObject& o) { return o.appearance.has_value(); });
  out << "object_id,label,x,y,z,yaw,length,width,height,parts,group"
      << (with_appearance ? ",instance\n" : "\n");
  for (const SceneObject& o : scene.objects) {
    double length = 2.0 * o.extent.half_extent.x();
    if (o.object_class == ObjectClass::kCable) {
      length = 0.0;
      for (const auto& p : o.parts) length += 2.0 * p.half_extent.x() - 2.0 * p.half_extent.y();
    }
    const std::string label =
        o.appearance ? o.appearance->category : std::string(toString(o.object_class));
    out << o.id.value() << ',' << label << ',' << formatDouble(o.extent.center_xy.x()) << ','
        << formatDouble(o.extent.center_xy.y()) << ',' << formatDouble(o.extent.z_min) << ','
        << formatDouble(o.extent.yaw) << ',' << formatDouble(length) << ','
        << formatDouble(2.0 * o.extent.half_extent.y()) << ','
        << formatDouble(o.extent.z_max - o.extent.z_min) << ',' << o.parts.size() << ',' << o.group;
    if (with_appearance) out << ',' << (o.appearance ? o.appearance->instance : std::string());
    out << '\n';
  }
  return out.str();
}

std::string formatSceneJson(const Scene& scene) {
  json j;
  j["bounds"] = {{"min", point(scene.bounds.min())}, {"max", point(scene.bounds.max())}};
  j["wall_height_m"] = json(scene.wall_height_m);
  j["rooms"] = json::array();
  for (const Room& r : scene.rooms) {
    j["rooms"].push_back(
        {{"id", r.id}, {"min", point(r.bounds.min())}, {"max", point(r.bounds.max())}});
  }
  j["walls"] = json::array();
  for (const Wall& w : scene.walls) {
    j["walls"].push_back(
        {{"a", point(w.a)}, {"b", point(w.b)}, {"thickness", json(w.thickness_m)}});
  }
  j["doorways"] = json::array();
  for (const Doorway& d : scene.doorways) {
    j["doorways"].push_back(
        {{"center", point(d.center)}, {"along", point(d.along)}, {"width", json(d.width_m)}});
  }
  j["furniture"] = json::array();
  for (const Furniture& f : scene.furniture) {
    json parts = json::array();
    for (const auto& p : f.parts) parts.push_back(boxJson(p));
    j["furniture"].push_back({{"type", std::string(toString(f.type))},
                              {"room", f.room},
                              {"extent", boxJson(f.extent)},
                              {"parts", parts}});
  }
  j["objects"] = json::array();
  for (const SceneObject& o : scene.objects) {
    json parts = json::array();
    for (const auto& p : o.parts) parts.push_back(boxJson(p));
    json object = {{"id", o.id.value()},
                   {"label", std::string(toString(o.object_class))},
                   {"room", o.room},
                   {"group", o.group},
                   {"extent", boxJson(o.extent)},
                   {"parts", parts}};
    if (o.appearance) {
      object["appearance"] = {{"category", o.appearance->category},
                              {"instance", o.appearance->instance}};
    }
    j["objects"].push_back(std::move(object));
  }
  j["false_positive_sites"] = json::array();
  for (const FalsePositiveSite& s : scene.false_positive_sites) {
    j["false_positive_sites"].push_back({{"id", s.id},
                                         {"looks_like", std::string(toString(s.looks_like))},
                                         {"extent", boxJson(s.extent)}});
  }
  return j.dump(1) + "\n";
}

Scene readSceneJson(const std::filesystem::path& file) { return SceneReader(file).read(); }

}  // namespace voxmatch::sim
