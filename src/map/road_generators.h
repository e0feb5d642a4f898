// Procedural road maps (DESIGN §2: the stand-in for nuScenes maps): straight
// and curved multi-lane roads, a four-way intersection with turning lanes and
// an on-ramp merge. Deterministic; lanes carry width, speed limit, left/right
// neighbours and successors, as hindsight.deployment/1 `map` needs.
//
// Conventions: traffic drives on the right; on a multi-lane carriageway lane
// index 0 is the RIGHTMOST lane; `left` of lane i is lane i + 1. Centrelines are
// sampled every `point_spacing_m` on curves (straight pieces keep only their
// end points).
#pragma once

#include <string>

#include "map/road_map.h"

namespace hindsight {

/// A straight one-way carriageway along `heading_rad` from `origin`.
/// Lane ids "<prefix><i>" (i = 0 rightmost).
struct StraightRoadOptions {
  int lanes = 3;                   ///< >= 1
  double length_m = 500.0;         ///< > 0
  double lane_width_m = 3.6;       ///< > 0
  double speed_limit_mps = 25.0;   ///< > 0
  Point2 origin;                   ///< centreline start of lane 0
  double heading_rad = 0.0;        ///< direction of travel
  std::string prefix = "l";
  std::string Validate() const;    ///< empty when valid
};
RoadMap MakeStraightRoad(const StraightRoadOptions& options);

/// A one-way carriageway: a straight lead-in, a circular arc, a straight
/// lead-out. Lanes concentric; lane ids "<prefix><i>".
struct CurvedRoadOptions {
  int lanes = 2;
  double lead_in_m = 100.0;        ///< >= 0
  double radius_m = 120.0;         ///< radius of the rightmost lane's centreline, > lanes * width
  double arc_rad = 1.5707963267948966;  ///< turned angle, + left turn, |arc| in (0, 2pi)
  double lead_out_m = 100.0;       ///< >= 0
  double lane_width_m = 3.6;
  double speed_limit_mps = 20.0;
  double point_spacing_m = 2.0;    ///< > 0
  std::string prefix = "c";
  std::string Validate() const;
};
RoadMap MakeCurvedRoad(const CurvedRoadOptions& options);

/// A four-way intersection centred at the origin: arms "e", "n", "w", "s"
/// (east +x, north +y, ...), each with `lanes` incoming and `lanes` outgoing
/// lanes. Lane ids: incoming "<arm>_in<i>", outgoing "<arm>_out<i>",
/// connectors "<from>_<to>_<i>" through the box (straight from every incoming
/// lane; a left turn from the leftmost, a right turn from the rightmost),
/// turns as circular arcs. Incoming lanes list their connectors as
/// successors; connectors list the outgoing lane. `major_axis` ("ew" or "ns")
/// is the priority road: the other arms yield (documented for the drivers;
/// recorded nowhere in the log).
struct IntersectionOptions {
  int lanes = 1;                 ///< lanes per direction per arm, 1..3
  double arm_length_m = 120.0;   ///< from the box edge outwards, > 0
  double lane_width_m = 3.6;
  double corner_radius_m = 6.0;  ///< extra radius of right turns beyond the box, >= 0
  double speed_limit_mps = 13.9;
  double point_spacing_m = 1.0;
  std::string Validate() const;
};
RoadMap MakeFourWayIntersection(const IntersectionOptions& options);
/// Half the side of the intersection box of `options` (m): the incoming
/// lanes end (and the outgoing lanes start) this far from the centre.
double IntersectionHalfSize(const IntersectionOptions& options);

/// An on-ramp merge: a `main_lanes` carriageway along +x ("m0" rightmost ...)
/// and a ramp lane "ramp" that joins from the right at an angle into an
/// acceleration lane "accel" alongside m0 from merge_start_m to
/// merge_start_m + merge_length_m, where it ends (its successor is m0's
/// continuation: m0 is split at the merge end into "m0" and "m0_after").
/// accel.left = m0; m0.right = accel.
struct MergeOptions {
  int main_lanes = 2;
  double length_m = 500.0;          ///< main carriageway length
  double merge_start_m = 200.0;     ///< where the acceleration lane starts
  double merge_length_m = 100.0;    ///< acceleration lane length
  double ramp_length_m = 120.0;     ///< ramp before the acceleration lane
  double ramp_angle_rad = 0.25;     ///< ramp approach angle to the main road
  double lane_width_m = 3.6;
  double speed_limit_mps = 25.0;
  double ramp_speed_limit_mps = 20.0;
  std::string Validate() const;
};
RoadMap MakeOnRampMerge(const MergeOptions& options);

}  // namespace hindsight
