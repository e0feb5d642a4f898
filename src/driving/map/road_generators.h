// Procedural road maps (docs/method.md §2: the stand-in for nuScenes maps): straight
// and curved multi-lane roads, a four-way intersection with turning lanes and
// an on-ramp merge. Deterministic; lanes carry width, speed limit, left/right
// neighbours and successors, as hindsight.deployment/1 `map` needs.
//
// Conventions: traffic drives on the right; on a multi-lane carriageway lane
// index 0 is the RIGHTMOST lane; `left` of lane i is lane i + 1. Centrelines are
// sampled every `point_spacing_m` (at most) on curves; straight pieces keep
// only their end points. A successor starts exactly where its predecessor
// ends. Every generator validates its options and throws InvalidInput with
// the message of Validate() (which names the field, its value and the rule).
#pragma once

#include <string>

#include "driving/map/road_map.h"

namespace hindsight {

/// A straight one-way carriageway along `heading_rad` from `origin`.
/// Lane ids "<prefix><i>" (i = 0 rightmost, lane i one width left of i - 1);
/// no successors.
struct StraightRoadOptions {
  int lanes = 3;                  ///< >= 1
  double length_m = 500.0;        ///< > 0
  double lane_width_m = 3.6;      ///< > 0
  double speed_limit_mps = 25.0;  ///< > 0
  Point2 origin;                  ///< centreline start of lane 0, finite
  double heading_rad = 0.0;       ///< direction of travel, finite
  std::string prefix = "l";       ///< non-empty
  std::string Validate() const;   ///< empty when valid
};
RoadMap MakeStraightRoad(const StraightRoadOptions& options);

/// A one-way carriageway: a straight lead-in from the origin along +x, a
/// circular arc, a straight lead-out. Lanes concentric (lane i one width left
/// of lane i - 1, all arcs about the same centre and split into the same
/// number of equal angular steps, so point k of neighbouring lanes is
/// abreast); lane ids "<prefix><i>"; no successors.
struct CurvedRoadOptions {
  int lanes = 2;             ///< >= 1
  double lead_in_m = 100.0;  ///< >= 0
  double radius_m = 120.0;   ///< radius of the rightmost lane's centreline, > lanes * width
  double arc_rad = 1.5707963267948966;  ///< turned angle, + left turn, |arc| in (0, 2pi)
  double lead_out_m = 100.0;            ///< >= 0
  double lane_width_m = 3.6;            ///< > 0
  double speed_limit_mps = 20.0;        ///< > 0
  double point_spacing_m = 2.0;         ///< > 0: the longest arc step, on the outermost lane
  std::string prefix = "c";             ///< non-empty
  std::string Validate() const;         ///< empty when valid
};
RoadMap MakeCurvedRoad(const CurvedRoadOptions& options);

/// A four-way intersection centred at the origin: arms "e", "n", "w", "s"
/// (east +x, north +y, ...), each with `lanes` incoming and `lanes` outgoing
/// lanes. Lane ids: incoming "<arm>_in<i>", outgoing "<arm>_out<i>",
/// connectors "<from>_<to>_<i>" through the box (straight from every incoming
/// lane; a left turn from the leftmost, a right turn from the rightmost),
/// turns as circular arcs. `<i>` of a connector is the incoming lane's index,
/// which is also the outgoing lane's: "e_w_1" joins e_in1 to w_out1; "e_n_0"
/// is the right turn (e_in0 -> n_out0), "e_s_<lanes-1>" the left turn. The
/// turns are quarter circles about a corner of the box on the entry edge: the
/// right turn about the corner on its right, radius corner_radius_m +
/// lane_width_m / 2; the left turn about the corner on its left, radius
/// IntersectionHalfSize + lane_width_m / 2.
/// Incoming lanes list their connectors as successors (right, straight,
/// left); connectors list the outgoing lane and have no neighbours. File
/// order: per arm (e, n, w, s) its incoming then its outgoing lanes, then
/// per arm its connectors. Which arms yield is the scenario's and the
/// drivers' choice (e.g. "ew" the priority road); the map records none.
struct IntersectionOptions {
  int lanes = 1;                  ///< lanes per direction per arm, 1..3
  double arm_length_m = 120.0;    ///< from the box edge outwards, > 0
  double lane_width_m = 3.6;      ///< > 0
  double corner_radius_m = 6.0;   ///< extra radius of right turns beyond the box, >= 0
  double speed_limit_mps = 13.9;  ///< > 0
  double point_spacing_m = 1.0;   ///< > 0: the longest arc step
  std::string Validate() const;   ///< empty when valid
};
RoadMap MakeFourWayIntersection(const IntersectionOptions& options);
/// Half the side of the intersection box of `options` (m): the incoming
/// lanes end (and the outgoing lanes start) this far from the centre;
/// lanes · lane_width_m + corner_radius_m.
double IntersectionHalfSize(const IntersectionOptions& options);

/// An on-ramp merge: a `main_lanes` carriageway along +x ("m0" rightmost ...)
/// and a ramp lane "ramp" that joins from the right at an angle into an
/// acceleration lane "accel" alongside m0 from merge_start_m to
/// merge_start_m + merge_length_m, where it ends (its successor is m0's
/// continuation: m0 is split at the merge end into "m0" and "m0_after").
/// accel.left = m0; m0.right = accel; m0_after.left = m1; the other main
/// lanes m1... run the whole length (m1.right = m0). Geometry: m0 along y = 0
/// from x = 0, m<i> at y = i · lane_width_m; accel at y = -lane_width_m until
/// the last taper_length_m, where a cosine taper (level at both ends) brings
/// it onto m0's centreline at the merge end, so that it ends where m0_after
/// starts. The ramp is a straight approach at ramp_angle_rad followed, over
/// its second half, by a right-hand arc that levels it onto accel's start.
/// File order: m0, m1, ..., m0_after, accel, ramp.
struct MergeOptions {
  int main_lanes = 2;                  ///< >= 1
  double length_m = 500.0;             ///< main carriageway length, > merge end
  double merge_start_m = 200.0;        ///< where the acceleration lane starts, >= 0
  double merge_length_m = 100.0;       ///< acceleration lane length (taper included), > 0
  double taper_length_m = 40.0;        ///< its final taper onto m0, in (0, merge_length_m)
  double ramp_length_m = 120.0;        ///< ramp before the acceleration lane, > 0
  double ramp_angle_rad = 0.25;        ///< ramp approach angle to the main road, (0, pi/2)
  double lane_width_m = 3.6;           ///< > 0
  double speed_limit_mps = 25.0;       ///< main lanes and accel, > 0
  double ramp_speed_limit_mps = 20.0;  ///< > 0
  double point_spacing_m = 2.0;        ///< longest step on the ramp arc and the taper, > 0
  std::string Validate() const;        ///< empty when valid
};
RoadMap MakeOnRampMerge(const MergeOptions& options);

}  // namespace hindsight
