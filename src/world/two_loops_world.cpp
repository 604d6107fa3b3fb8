// The built-in "two_loops" world: exact geometry as documented in synthetic_world.h. Two corridor
// loops in a figure eight (a four-way crossing), a 4 x 4 m room in the north corridor of loop B.
#include <cmath>
#include <cstdio>
#include <string>

#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "world/scene_generator_internal.h"

namespace navspace {
namespace {

// Loop A (south-west): outer rectangle [0, 8.0] x [0, 7.0], block A [1.6, 6.4] x [1.5, 5.3].
// Loop B (north-east): outer rectangle [6.4, 16.0] x [5.3, 14.0], block B [8.0, 14.5] x
// [7.0, 12.2] minus the room's notch. The rectangles overlap in the crossing [6.4, 8.0] x
// [5.3, 7.0], where four corridors meet. Room [9.4, 13.4] x [11.1, 15.1], centred on the
// centreline of B's north corridor.
constexpr double kAx1 = 8.0, kAy1 = 7.0;            // loop A outer (from the origin)
constexpr double kBlockAx0 = 1.6, kBlockAx1 = 6.4;  // block A
constexpr double kBlockAy0 = 1.5, kBlockAy1 = 5.3;
constexpr double kBx0 = kBlockAx1, kBy0 = kBlockAy1;  // loop B outer
constexpr double kBx1 = 16.0, kBy1 = 14.0;
constexpr double kBlockBx0 = kAx1, kBlockBx1 = 14.5;  // block B
constexpr double kBlockBy0 = kAy1, kBlockBy1 = 12.2;
constexpr double kRoomX0 = 9.4, kRoomX1 = 13.4;  // room
constexpr double kRoomY0 = 11.1, kRoomY1 = 15.1;
constexpr double kLapHalf = 1.1;  // half side of the drive's lap in the room (0.9 m off the walls)
constexpr double kCeiling = 2.5;
constexpr double kMaxTurnRadius = kLapHalf / 2.0;

constexpr double kHallCeiling = 1.5 * kCeiling;  // the high_hall world's room

internal::SceneSpec TwoLoopsSpec(bool barren_stretches, bool high_hall) {
  internal::SceneSpec spec;
  GroundTruth& t = spec.truth;
  t.name = high_hall ? "high_hall" : "two_loops";
  t.floor_z = 0.0;
  t.ceiling_z = kCeiling;
  if (high_hall) {
    t.ceiling_zones = {{{Vec2(kRoomX0, kRoomY0), Vec2(kRoomX1, kRoomY0), Vec2(kRoomX1, kRoomY1),
                         Vec2(kRoomX0, kRoomY1)},
                        kHallCeiling}};
    spec.zone_ceiling_multiplier = 6.0;  // beams and lights: a textured hall ceiling
  }
  // Corridor widths and half widths (band depths).
  const double a_south = kBlockAy0 / 2, a_west = kBlockAx0 / 2;
  const double vertical = (kAx1 - kBlockAx1) / 2;    // A east = B west, through the crossing
  const double horizontal = (kAy1 - kBlockAy1) / 2;  // A north = B south, through the crossing
  const double b_east = (kBx1 - kBlockBx1) / 2, b_north = (kBy1 - kBlockBy1) / 2;
  const double room = (kRoomX1 - kRoomX0) / 2;
  const Vec2 o0(0, 0), o1(kAx1, 0), o2(kAx1, kBy0), o3(kBx1, kBy0), o4(kBx1, kBy1),
      o5(kRoomX1, kBy1), o6(kRoomX1, kRoomY1), o7(kRoomX0, kRoomY1), o8(kRoomX0, kBy1),
      o9(kBx0, kBy1), o10(kBx0, kAy1), o11(0, kAy1);
  t.outer_boundaries = {{o0, o1, o2, o3, o4, o5, o6, o7, o8, o9, o10, o11}};
  const Vec2 a0(kBlockAx0, kBlockAy0), a1(kBlockAx1, kBlockAy0), a2(kBlockAx1, kBlockAy1),
      a3(kBlockAx0, kBlockAy1);
  const Vec2 b0(kBlockBx0, kBlockBy0), b1(kBlockBx1, kBlockBy0), b2(kBlockBx1, kBlockBy1),
      b3(kRoomX1, kBlockBy1), b4(kRoomX1, kRoomY0), b5(kRoomX0, kRoomY0), b6(kRoomX0, kBlockBy1),
      b7(kBlockBx0, kBlockBy1);
  t.obstacles = {{a0, a1, a2, a3}, {b0, b1, b2, b3, b4, b5, b6, b7}};
  // Free space on the left of a -> b: outer walls counter-clockwise, block walls clockwise (seen
  // from above). Outer walls in counter-clockwise order from the origin, then each block's walls
  // in counter-clockwise order from its south wall.
  t.walls = {
      {o0, o1, 1, true, a_south},        // A south
      {o1, o2, 2, true, vertical},       // A east
      {o2, o3, 3, true, horizontal},     // B south
      {o3, o4, 4, true, b_east},         // B east
      {o4, o5, 5, true, b_north},        // B north, east of the room
      {o5, o6, 6, true, room},           // room, east side (north of the corridor)
      {o6, o7, 7, true, room},           // room, north
      {o7, o8, 8, true, room},           // room, west side (north of the corridor)
      {o8, o9, 9, true, b_north},        // B north, west of the room
      {o9, o10, 10, true, vertical},     // B west
      {o10, o11, 11, true, horizontal},  // A north
      {o11, o0, 12, true, a_west},       // A west
      {a1, a0, 13, false, a_south},      // block A south
      {a2, a1, 14, false, vertical},     // block A east
      {a3, a2, 15, false, horizontal},   // block A north
      {a0, a3, 16, false, a_west},       // block A west
      {b1, b0, 17, false, horizontal},   // block B south
      {b2, b1, 18, false, b_east},       // block B east
      {b3, b2, 19, false, b_north},      // block B north, east of the room
      {b4, b3, 20, false, room},         // room, east side (south of the corridor)
      {b5, b4, 21, false, room},         // room, south
      {b6, b5, 22, false, room},         // room, west side (south of the corridor)
      {b7, b6, 23, false, b_north},      // block B north, west of the room
      {b0, b7, 24, false, vertical},     // block B west
  };
  t.UpdateBounds();
  // Corridor centrelines: y = ys (A south), x = xv (A east, B west), y = yn (B north, through the
  // room), x = xe (B east), y = yh (B south, A north), x = xw (A west). The drive starts at
  // (2.5, ys) heading +x, goes north through the crossing, laps the room clockwise, and comes back
  // west through the crossing.
  const double ys = a_south, xv = kBlockAx1 + vertical, yn = kBlockBy1 + b_north,
               xe = kBlockBx1 + b_east, yh = kBlockAy1 + horizontal, xw = a_west;
  const double xm = (kRoomX0 + kRoomX1) / 2, l0 = xm - kLapHalf, l1 = xm + kLapHalf;
  spec.waypoints = {Vec2(2.5, ys),
                    Vec2(xv, ys),
                    Vec2(xv, yn),  // straight through the crossing
                    Vec2(l0, yn),
                    Vec2(l0, yn + kLapHalf),
                    Vec2(l1, yn + kLapHalf),
                    Vec2(l1, yn - kLapHalf),
                    Vec2(l0, yn - kLapHalf),
                    Vec2(l0, yn),  // room lap
                    Vec2(xe, yn),
                    Vec2(xe, yh),
                    Vec2(xw, yh),  // straight through the crossing
                    Vec2(xw, ys)};
  if (barren_stretches) {
    // Full-height stretches without features, at least 2.4 m from every turn.
    spec.barren = {{2, 2.5, 4.0, 0.0, kCeiling},  {3, 3.5, 5.0, 0.0, kCeiling},
                   {9, 3.5, 5.0, 0.0, kCeiling},  {10, 1.8, 3.3, 0.0, kCeiling},
                   {12, 1.7, 3.1, 0.0, kCeiling}, {16, 3.0, 4.5, 0.0, kCeiling},
                   {23, 1.5, 3.0, 0.0, kCeiling}};
  }
  // Posters, also at least 2.4 m from every turn (outside the corner zones).
  spec.textured = {{0, 3.4, 4.4, 0.3, 1.5},
                   {1, 3.2, 4.2, 0.4, 1.4},
                   {11, 3.2, 3.9, 0.2, 1.2},
                   {15, 1.6, 2.3, 0.0, 1.0},
                   {17, 2.0, 3.0, 0.5, 1.8}};
  return spec;
}

SyntheticWorld MakeTwoLoops(const SquareLoopOptions& o, bool high_hall) {
  o.Validate();
  if (o.turn_radius > kMaxTurnRadius) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.17g", o.turn_radius);
    throw OptionError("SquareLoopOptions.turn_radius", buf,
                      "0 <= turn_radius <= 0.55 in the two_loops world (the lap in the room)");
  }
  return internal::GenerateWorld(TwoLoopsSpec(o.barren_stretches, high_hall),
                                 internal::ToPointModel(o));
}

}  // namespace

SyntheticWorld MakeTwoLoopsWorld(const SquareLoopOptions& o) { return MakeTwoLoops(o, false); }

SyntheticWorld MakeHighHallWorld(const SquareLoopOptions& o) { return MakeTwoLoops(o, true); }

}  // namespace navspace
