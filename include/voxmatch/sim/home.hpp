#pragma once
// Floor plans, furniture and clutter of a synthetic home.

#include <optional>
#include <string_view>

#include "voxmatch/sim/random.hpp"
#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

/// How much clutter lies on the floor. `cluttered` places objects 10–30 cm apart and in
/// groups (shoes in pairs by a door, socks by clothing, toys in heaps, cables by power
/// strips): the case where floor polygons of different objects overlap. `mixed` draws one of
/// the other three per home (20 % sparse, 40 % normal, 40 % cluttered).
enum class ClutterLevel { kSparse, kNormal, kCluttered, kMixed };
[[nodiscard]] std::string_view toString(ClutterLevel level);
[[nodiscard]] std::optional<ClutterLevel> parseClutterLevel(std::string_view text);

struct HomeOptions {
  int min_rooms = 1;  ///< rooms per home, drawn uniformly in [min_rooms, max_rooms] (1–6)
  int max_rooms = 4;
  double min_room_side_m = 2.4;   ///< no room is narrower than this
  double room_area_min_m2 = 9.0;  ///< mean room area is drawn in this range
  double room_area_max_m2 = 18.0;
  ClutterLevel clutter = ClutterLevel::kNormal;
  /// Objects per m² of free floor; ≤ 0 takes the level's default (sparse 0.25, normal 0.6,
  /// cluttered 1.2). Fewer may fit: placement gives up after 80 tries per object.
  double density_per_m2 = 0.0;
  int false_positive_sites_max = 2;  ///< rug patterns, shadows: 0 … this many per home
  double wall_height_m = 2.5;
  double wall_thickness_m = 0.1;
  double doorway_width_m = 0.85;

  /// Throws OptionError naming the field: rooms outside 1–6 or min > max, sizes not
  /// positive, a density above 5 per m², a doorway narrower than 0.6 m.
  void validate() const;
};

/// Objects per m² for a level (not kMixed) when HomeOptions::density_per_m2 is unset.
[[nodiscard]] double defaultDensity(ClutterLevel level);

/// Draws one home with a number of rooms drawn uniformly in [min_rooms, max_rooms]. Rooms
/// come from recursive splits of the home rectangle, each split a wall with one doorway (so
/// every room is reachable); furniture stands against walls (sofas,
/// beds, cabinets) or in the open (tables with chairs), clear of doorways; objects rest on
/// free floor, including under tables and chairs, never overlapping furniture legs, solid
/// furniture, walls, doorways or each other, mostly along walls and beside furniture.
/// Neither furniture (0.35 m) nor clutter (0.3 m) comes near the straight way from a doorway
/// to the middle of each of its rooms, so the robot can reach every room. Object ids are 0, 1, 2, …
/// in placement order.
[[nodiscard]] Scene generateHome(const HomeOptions& options, Rng& rng);

}  // namespace voxmatch::sim
