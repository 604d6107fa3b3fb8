#include "navspace/output/map_files.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/parallel_internal.h"
#include "io/text_internal.h"
#include "output/json_writer_internal.h"
#include "output/map_files_internal.h"
#include "navspace/core/error.h"
#include "navspace/geometry/chebyshev.h"
#include "navspace/geometry/vertices.h"
#include "navspace/pipeline/build.h"

namespace navspace {
namespace {

using nlohmann::json;

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

using internal::FormatNumber;

std::string FormatVec(const Vec3& v) {
  return "(" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + ")";
}

Vec3 ReadVec(const json& j, const std::string& source, const std::string& field) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number()) {
    throw InputError(source, 0, "field '" + field + "' must be an array of 3 numbers");
  }
  const Vec3 v(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxMapExtent) {
    throw InputError(source, 0,
                     "field '" + field + "' holds a coordinate that is not finite or beyond " +
                         FormatNumber(kMaxMapExtent));
  }
  return v;
}

// A region read from a file is what the planners and the certificate trust: bounded, with an
// interior, its seed and ellipsoid inside, its vertices those of {A x <= b}. Tolerances are
// relative to the region's size (and to the coordinates' magnitude, for maps far from the origin).
void CheckRegion(Region& r, bool has_ellipsoid, const std::string& source,
                 const std::string& where) {
  const Polytope& P = r.polytope;
  // Solved about the seed, so maps far from the origin keep their precision.
  const Polytope local(P.A(), P.b() - P.A() * r.seed);
  const double reach = local.b().cwiseAbs().maxCoeff();
  const ChebyshevBall ball = ComputeChebyshevBall(local, Vec3::Zero(), 1e-6 * reach);
  if (!ball.ok) {
    // Unbounded or empty: inside a box far larger than the region, an empty set stays empty and
    // an unbounded one gets an interior.
    Polytope boxed = local;
    for (int k = 0; k < 3; ++k) {
      boxed.AddFace(Vec3::Unit(k), 1e6 * reach);
      boxed.AddFace(-Vec3::Unit(k), 1e6 * reach);
    }
    const ChebyshevBall big = ComputeChebyshevBall(boxed, Vec3::Zero(), 1e-6 * reach);
    throw InputError(source, 0,
                     where + (big.ok && big.radius > 0.0
                                  ? ": A and b do not bound a region (the polytope is unbounded)"
                                  : ": A and b leave no interior (the polytope is empty or flat)"));
  }
  if (!(ball.radius > 0.0)) {
    throw InputError(source, 0,
                     where + ": A and b leave no interior (the polytope is empty or flat)");
  }
  PolytopeMesh mesh;
  try {
    mesh = ComputePolytopeMesh(local, ball.center, 1e-9 * ball.radius);
  } catch (const std::invalid_argument&) {
    throw InputError(source, 0,
                     where + ": A and b do not bound a region (the polytope is unbounded)");
  }
  for (Vec3& v : mesh.vertices) v += r.seed;
  // What the file may leave out is filled in from A and b: the vertices and triangles, and as
  // the ellipsoid the largest ball (inscribed, though not of maximum volume).
  const bool has_vertices = !r.vertices.empty();
  if (!has_ellipsoid) {
    r.ellipsoid.C = ball.radius * Mat3::Identity();
    r.ellipsoid.d = ball.center + r.seed;
  }
  Vec3 lo = mesh.vertices.front(), hi = lo;
  for (const Vec3& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double size = (hi - lo).norm();
  const double magnitude = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  const double tol = 1e-6 * size + 1e-12 * magnitude;
  if (const double out = P.SignedViolation(r.seed); out > tol) {
    throw InputError(
        source, 0,
        where + ": its seed " + FormatVec(r.seed) + " lies outside it by " + FormatNumber(out));
  }
  if (has_vertices) {  // optional in the file
    for (const Vec3& v : r.vertices) {
      if (P.SignedViolation(v) > tol) {
        throw InputError(source, 0,
                         where + ".vertices: " + FormatVec(v) + " lies outside A x <= b by " +
                             FormatNumber(P.SignedViolation(v)));
      }
    }
    for (const Vec3& v : mesh.vertices) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const Vec3& w : r.vertices) nearest = std::min(nearest, (v - w).norm());
      if (nearest > tol) {
        throw InputError(source, 0,
                         where + ".vertices: A and b have a vertex at " + FormatVec(v) +
                             " that is not listed (nearest listed vertex " + FormatNumber(nearest) +
                             " away): A, b and the vertices do not describe the same region");
      }
    }
  }
  const Mat3& C = r.ellipsoid.C;
  if (has_ellipsoid && (!C.allFinite() || !r.ellipsoid.d.allFinite() || !(C.determinant() > 0.0))) {
    throw InputError(source, 0, where + ".ellipsoid: C must be finite and positive definite");
  }
  for (int i = 0; has_ellipsoid && i < P.num_faces(); ++i) {
    const Vec3 a = P.A().row(i).transpose();
    const double beyond = (C.transpose() * a).norm() + a.dot(r.ellipsoid.d) - P.b()(i);
    if (beyond > tol) {
      throw InputError(source, 0,
                       where + ".ellipsoid: reaches " + FormatNumber(beyond) + " beyond face " +
                           std::to_string(i));
    }
  }
  if (!has_vertices) {
    r.vertices = std::move(mesh.vertices);
    r.triangles = std::move(mesh.triangles);
  }
}

const json& Require(const json& j, const char* key, const std::string& source,
                    const std::string& where) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(source, 0, where + ": missing field '" + key + "'");
  }
  return j.at(key);
}

json VerticalJson(const VerticalEstimate& v) {
  json out = {{"up", Vec(v.up)},
              {"up_source", v.up_source},
              {"floor_height", v.floor_height},
              {"floor_from_points", v.floor_from_points},
              {"floor_held", v.floor_held},
              {"floor_support", v.floor_support},
              {"ceiling_height", v.ceiling_height},
              {"ceiling_from_points", v.ceiling_from_points},
              {"ceiling_held", v.ceiling_held},
              {"ceiling_support", v.ceiling_support},
              {"path_min_height", v.path_min_height},
              {"path_max_height", v.path_max_height},
              {"tile_size", v.tile_size},
              {"tile_origin", Vec(v.tile_origin)}};
  json tiles = json::array();
  for (const VerticalEstimate::Tile& t : v.tiles) {
    tiles.push_back({{"i", t.i},
                     {"j", t.j},
                     {"floor_height", t.floor_height},
                     {"ceiling_height", t.ceiling_height},
                     {"floor_support", t.floor_support},
                     {"ceiling_support", t.ceiling_support},
                     {"min", {t.min.x(), t.min.y()}},
                     {"max", {t.max.x(), t.max.y()}}});
  }
  out["tiles"] = tiles;
  return out;
}

double ReadFinite(const json& j, const char* key, const std::string& source,
                  const std::string& where) {
  const json& v = Require(j, key, source, where);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw InputError(source, 0, where + "." + key + " must be a finite number");
  }
  return v.get<double>();
}

Eigen::Vector2d ReadVec2(const json& j, const std::string& source, const std::string& field) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number() ||
      !std::isfinite(j[0].get<double>()) || !std::isfinite(j[1].get<double>())) {
    throw InputError(source, 0, "field '" + field + "' must be an array of 2 finite numbers");
  }
  return {j[0].get<double>(), j[1].get<double>()};
}

Vec3 ReadUnit(const json& j, const std::string& source, const std::string& field) {
  const Vec3 v = ReadVec(j, source, field);
  if (std::abs(v.norm() - 1.0) > 1e-6) {
    throw InputError(source, 0, "field '" + field + "' must be a unit vector");
  }
  return v;
}

VerticalEstimate ReadVertical(const json& j, const std::string& source) {
  const std::string where = "vertical";
  VerticalEstimate v;
  v.up = ReadUnit(Require(j, "up", source, where), source, "vertical.up");
  v.up_source = Require(j, "up_source", source, where).get<std::string>();
  v.floor_height = ReadFinite(j, "floor_height", source, where);
  v.ceiling_height = ReadFinite(j, "ceiling_height", source, where);
  if (!(v.floor_height < v.ceiling_height)) {
    throw InputError(source, 0, "vertical: the floor must lie below the ceiling");
  }
  v.floor_from_points = j.value("floor_from_points", false);
  v.ceiling_from_points = j.value("ceiling_from_points", false);
  v.floor_held = j.value("floor_held", false);
  v.ceiling_held = j.value("ceiling_held", false);
  v.floor_support = j.value("floor_support", 0);
  v.ceiling_support = j.value("ceiling_support", 0);
  v.path_min_height = ReadFinite(j, "path_min_height", source, where);
  v.path_max_height = ReadFinite(j, "path_max_height", source, where);
  v.tile_size = ReadFinite(j, "tile_size", source, where);
  v.tile_origin = ReadVec(Require(j, "tile_origin", source, where), source, "vertical.tile_origin");
  if (v.tile_size < 0.0) throw InputError(source, 0, "vertical.tile_size must be >= 0");
  if (j.contains("tiles")) {
    if (!j["tiles"].is_array()) throw InputError(source, 0, "vertical.tiles must be an array");
    if (!j["tiles"].empty() && !(v.tile_size > 0.0)) {
      throw InputError(source, 0, "vertical.tiles are given, but tile_size is not > 0");
    }
    for (size_t k = 0; k < j["tiles"].size(); ++k) {
      const json& jt = j["tiles"][k];
      const std::string w = "vertical.tiles[" + std::to_string(k) + "]";
      VerticalEstimate::Tile t;
      t.i = Require(jt, "i", source, w).get<long>();
      t.j = Require(jt, "j", source, w).get<long>();
      t.floor_height = ReadFinite(jt, "floor_height", source, w);
      t.ceiling_height = ReadFinite(jt, "ceiling_height", source, w);
      t.floor_support = jt.value("floor_support", 0);
      t.ceiling_support = jt.value("ceiling_support", 0);
      t.min = ReadVec2(Require(jt, "min", source, w), source, w + ".min");
      t.max = ReadVec2(Require(jt, "max", source, w), source, w + ".max");
      if (!v.tiles.empty() &&
          std::make_pair(v.tiles.back().i, v.tiles.back().j) >= std::make_pair(t.i, t.j)) {
        throw InputError(source, 0, w + ": tiles must be sorted by (i, j) without repeats");
      }
      v.tiles.push_back(t);
    }
  }
  return v;
}

RegionStatus ParseStatus(const json& j, const std::string& source, const std::string& where) {
  const std::string text = j.get<std::string>();
  for (RegionStatus s :
       {RegionStatus::kConverged, RegionStatus::kIterationLimit, RegionStatus::kSeedBlocked}) {
    if (text == ToString(s)) return s;
  }
  throw InputError(
      source, 0,
      where + ".status is '" + text + "', expected converged, iteration_limit or seed_blocked");
}

// One region of regions.json's "regions" array (as an element of it, in writer w).
void WriteRegion(const Region& r, internal::JsonWriter& w) {
  using Layout = internal::JsonWriter::Layout;
  w.BeginObject();
  w.IntegerField("id", r.id);
  w.Key("seed");
  w.Vector3(r.seed);
  w.NumberField("path_length", r.path_length);
  w.Key("A");
  w.BeginArray(Layout::kLines);
  for (int i = 0; i < r.polytope.num_faces(); ++i) w.Vector3(r.polytope.A().row(i));
  w.EndArray();
  w.Key("b");
  w.BeginArray();
  for (int i = 0; i < r.polytope.num_faces(); ++i) w.Number(r.polytope.b()(i));
  w.EndArray();
  w.Key("ellipsoid");
  w.BeginObject();
  w.Key("C");
  w.BeginArray(Layout::kLines);
  for (int i = 0; i < 3; ++i) w.Vector3(r.ellipsoid.C.row(i));
  w.EndArray();
  w.Key("d");
  w.Vector3(r.ellipsoid.d);
  w.EndObject();
  w.Key("vertices");
  w.BeginArray(Layout::kLines);
  for (const Vec3& v : r.vertices) w.Vector3(v);
  w.EndArray();
  w.Key("triangles");
  w.BeginArray(Layout::kLines);
  for (const auto& t : r.triangles) {
    w.BeginArray();
    for (const int k : t) w.Integer(k);
    w.EndArray();
  }
  w.EndArray();
  w.StringField("status", ToString(r.status));
  w.IntegerField("iterations", r.iterations);
  w.Key("contains_next_seed");
  w.Bool(r.contains_next_seed);
  w.IntegerField("obstacle_points", r.obstacle_points);
  w.NumberField("time_s", r.time_s);
  w.Key("certificate");
  w.BeginObject();
  w.IntegerField("points_checked", r.certificate.points_checked);
  w.IntegerField("segments_checked", r.certificate.segments_checked);
  w.IntegerField("violations", r.certificate.violations);
  w.NumberField("min_point_clearance", r.certificate.min_point_clearance);
  w.EndObject();
  w.EndObject();
}

// Values 0 to n - 1 of the array open in `w`, written by write(i, part) in parallel chunks of
// `per_chunk` (formatting the numbers is most of the time) and spliced in order: the same text
// as one writer's. Each part reserves `bytes_per_value` a value (grown by doubling, a part copied
// itself about once more).
template <class WriteOne>
void WriteInChunks(internal::JsonWriter& w, size_t n, size_t per_chunk, size_t bytes_per_value,
                   const WriteOne& write) {
  std::vector<std::string> parts((n + per_chunk - 1) / per_chunk);
  internal::ParallelFor(parts.size(), 0, [&](size_t c) {
    const size_t begin = c * per_chunk, end = std::min(n, begin + per_chunk);
    internal::JsonWriter part = w.Part(c == 0);
    part.Reserve(bytes_per_value * (end - begin));
    for (size_t i = begin; i < end; ++i) write(i, part);
    parts[c] = part.Fragment();
  });
  for (const std::string& part : parts) w.Splice(part);
}

}  // namespace

std::string RegionsToJson(const FreeSpaceMap& map) {
  // Streamed (json_writer_internal.h): the built-in world's 2 MB took 28 ms through a document.
  using Layout = internal::JsonWriter::Layout;
  internal::JsonWriter w;
  // About 30 bytes a number (the built-in world's 1.4 MB, 167 regions): one allocation. A pair
  // of regions writes 2 numbers, a pose 8 (position, orientation, time), a frontier wall 6.
  constexpr size_t kBytesPerNumber = 30;
  size_t region_numbers = 0;
  for (const Region& r : map.regions) {
    region_numbers +=
        4 * r.polytope.num_faces() + 3 * r.vertices.size() + 3 * r.triangles.size() + 32;
  }
  const size_t numbers = region_numbers + 2 * map.adjacency.size() + 8 * map.trajectory.size() +
                         6 * map.frontier_walls.size() + 256;
  w.Reserve(kBytesPerNumber * numbers);
  w.BeginObject();
  w.StringField("format", "navspace.regions/1");
  w.StringField("units", "map");
  w.NumberField("margin", map.margin);
  w.Key("regions");
  w.BeginArray(Layout::kLines);
  const size_t region_bytes =
      map.regions.empty() ? 0 : kBytesPerNumber * (region_numbers / map.regions.size());
  WriteInChunks(w, map.regions.size(), 16, region_bytes,
                [&](size_t i, internal::JsonWriter& part) { WriteRegion(map.regions[i], part); });
  w.EndArray();
  w.Key("adjacency");
  w.BeginArray(Layout::kLines);
  for (const auto& [i, j] : map.adjacency) {
    w.BeginArray();
    w.Integer(i);
    w.Integer(j);
    w.EndArray();
  }
  w.EndArray();
  // Positions as [x, y, z] (what every reader of the format takes), orientations (qx, qy, qz,
  // qw, camera convention) and time stamps beside them, null where the input had none.
  w.Key("trajectory");
  w.BeginArray(Layout::kLines);
  for (const Pose& p : map.trajectory) w.Vector3(p.position);
  w.EndArray();
  w.Key("trajectory_orientations");
  w.BeginArray(Layout::kLines);
  for (const Pose& p : map.trajectory) {
    if (!p.has_orientation) {
      w.Null();
      continue;
    }
    const Eigen::Quaterniond& q = p.orientation;
    w.BeginArray();
    for (const double c : {q.x(), q.y(), q.z(), q.w()}) w.Number(c);
    w.EndArray();
  }
  w.EndArray();
  w.Key("trajectory_timestamps");
  w.BeginArray();
  for (const Pose& p : map.trajectory) w.Number(p.timestamp);  // null where not finite
  w.EndArray();
  w.Key("up");
  w.Vector3(map.up);
  if (map.vertical) {
    w.Key("vertical");
    w.Raw(VerticalJson(*map.vertical).dump());
  }
  w.Key("frontier_walls");
  w.BeginArray(Layout::kLines);
  // In chunks too: the built-in world's 2,763 walls are a quarter of the file.
  WriteInChunks(w, map.frontier_walls.size(), 512, 6 * kBytesPerNumber,
                [&](size_t i, internal::JsonWriter& part) {
                  const Segment& g = map.frontier_walls[i];
                  part.BeginArray();
                  for (const double x : {g.a.x(), g.a.y(), g.a.z(), g.b.x(), g.b.y(), g.b.z()})
                    part.Number(x);
                  part.EndArray();
                });
  w.EndArray();
  w.Key("obstacles");
  w.BeginObject();
  w.StringField("file", "obstacles.ply");
  w.IntegerField("count", static_cast<long long>(map.obstacles.size()));
  w.EndObject();
  w.EndObject();
  return w.Finish();
}

FreeSpaceMap RegionsFromJson(const std::string& text, const std::string& source) {
  return internal::RegionsFromJsonDocument(internal::ParseRegionsJson(text, source), source);
}

namespace internal {

json ParseRegionsJson(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (
      const json::exception& e) {  // parse_error, and out_of_range for a number beyond the doubles
    throw InputError(source, 0, std::string("not valid JSON: ") + e.what());
  }
}

FreeSpaceMap RegionsFromJsonDocument(const json& root, const std::string& source) {
  // The typed reads below (get, value) throw nlohmann's type errors on a field of the wrong kind.
  try {
    const json& format = Require(root, "format", source, "top level");
    if (format != "navspace.regions/1") {
      throw InputError(source, 0,
                       "format is '" + format.dump() + "', expected 'navspace.regions/1'");
    }
    FreeSpaceMap map;
    if (root.contains("margin")) {
      map.margin = root["margin"].get<double>();
      if (!std::isfinite(map.margin) || map.margin < 0.0) {
        throw InputError(source, 0,
                         "margin must be finite and >= 0, not " + FormatNumber(map.margin));
      }
    }
    const json& regions = Require(root, "regions", source, "top level");
    if (!regions.is_array()) throw InputError(source, 0, "field 'regions' must be an array");
    for (size_t k = 0; k < regions.size(); ++k) {
      const json& jr = regions[k];
      const std::string where = "region " + std::to_string(k);
      Region r;
      r.id = static_cast<int>(k);
      r.seed = ReadVec(Require(jr, "seed", source, where), source, where + ".seed");
      const json& A = Require(jr, "A", source, where);
      const json& b = Require(jr, "b", source, where);
      if (!A.is_array() || !b.is_array() || A.size() != b.size() || A.size() < 4) {
        throw InputError(source, 0, where + ": 'A' and 'b' must be arrays of equal length >= 4");
      }
      Polytope::MatrixX3 Am(A.size(), 3);
      Eigen::VectorXd bv(b.size());
      for (size_t i = 0; i < A.size(); ++i) {
        Am.row(i) = ReadVec(A[i], source, where + ".A").transpose();
        if (!b[i].is_number()) throw InputError(source, 0, where + ".b: entries must be numbers");
        bv(i) = b[i].get<double>();
        if (!std::isfinite(bv(i)) || std::abs(bv(i)) > kMaxMapExtent) {
          throw InputError(source, 0,
                           where + ".b: entry " + std::to_string(i) + " is not finite or beyond " +
                               FormatNumber(kMaxMapExtent));
        }
      }
      try {
        r.polytope = Polytope(Am, bv);
      } catch (const std::invalid_argument& e) {
        throw InputError(source, 0, where + ": " + e.what());
      }
      if (jr.contains("ellipsoid")) {
        const json& C = Require(jr["ellipsoid"], "C", source, where + ".ellipsoid");
        if (!C.is_array() || C.size() != 3) {
          throw InputError(source, 0, where + ".ellipsoid.C must be 3 rows of 3 numbers");
        }
        for (int i = 0; i < 3; ++i) {
          r.ellipsoid.C.row(i) = ReadVec(C[i], source, where + ".ellipsoid.C").transpose();
        }
        r.ellipsoid.d = ReadVec(Require(jr["ellipsoid"], "d", source, where + ".ellipsoid"), source,
                                where + ".ellipsoid.d");
      }
      if (jr.contains("vertices")) {
        for (const json& v : jr["vertices"])
          r.vertices.push_back(ReadVec(v, source, where + ".vertices"));
      }
      if (jr.contains("triangles")) {
        for (const json& t : jr["triangles"]) {
          std::array<int, 3> tri = t.get<std::array<int, 3>>();
          for (int i : tri) {
            if (i < 0 || i >= static_cast<int>(r.vertices.size())) {
              throw InputError(source, 0,
                               where + ".triangles: index " + std::to_string(i) + " out of range");
            }
          }
          r.triangles.push_back(tri);
        }
      }
      if (jr.contains("path_length")) r.path_length = jr["path_length"].get<double>();
      if (jr.contains("status")) r.status = ParseStatus(jr["status"], source, where);
      r.iterations = jr.value("iterations", 0);
      r.contains_next_seed = jr.value("contains_next_seed", false);
      r.obstacle_points = jr.value("obstacle_points", 0);
      r.time_s = jr.value("time_s", 0.0);
      if (jr.contains("certificate")) {
        const json& c = jr["certificate"];
        r.certificate.points_checked = c.value("points_checked", 0);
        r.certificate.segments_checked = c.value("segments_checked", 0);
        r.certificate.violations = c.value("violations", 0);
        r.certificate.min_point_clearance = c.value("min_point_clearance", 0.0);
      }
      CheckRegion(r, jr.contains("ellipsoid"), source, where);
      map.regions.push_back(std::move(r));
    }
    if (root.contains("adjacency")) {
      for (const json& e : root["adjacency"]) {
        const auto pair = e.get<std::array<int, 2>>();
        const int n = static_cast<int>(map.regions.size());
        if (pair[0] == pair[1])
          throw InputError(source, 0,
                           "adjacency pairs region " + std::to_string(pair[0]) + " with itself");
        if (pair[0] < 0 || pair[1] < 0 || pair[0] >= n || pair[1] >= n) {
          throw InputError(source, 0,
                           "adjacency names region " + std::to_string(std::max(pair[0], pair[1])) +
                               " of " + std::to_string(n));
        }
        map.adjacency.emplace_back(pair[0], pair[1]);
      }
    }
    if (root.contains("trajectory")) {
      for (const json& p : root["trajectory"]) {
        Pose pose;
        pose.position = ReadVec(p, source, "trajectory");
        map.trajectory.push_back(pose);
      }
      const size_t n = map.trajectory.size();
      if (root.contains("trajectory_orientations")) {
        const json& q = root["trajectory_orientations"];
        if (!q.is_array() || q.size() != n) {
          throw InputError(
              source, 0,
              "trajectory_orientations must hold one entry per pose (" + std::to_string(n) + ")");
        }
        for (size_t i = 0; i < n; ++i) {
          if (q[i].is_null()) continue;
          if (!q[i].is_array() || q[i].size() != 4) {
            throw InputError(source, 0,
                             "trajectory_orientations[" + std::to_string(i) +
                                 "] must be null or [qx, qy, qz, qw]");
          }
          const Eigen::Quaterniond o(q[i][3].get<double>(), q[i][0].get<double>(),
                                     q[i][1].get<double>(), q[i][2].get<double>());
          if (!o.coeffs().allFinite() || std::abs(o.norm() - 1.0) > 1e-6) {
            throw InputError(
                source, 0,
                "trajectory_orientations[" + std::to_string(i) + "] is not a unit quaternion");
          }
          map.trajectory[i].orientation = o;
          map.trajectory[i].has_orientation = true;
        }
      }
      if (root.contains("trajectory_timestamps")) {
        const json& t = root["trajectory_timestamps"];
        if (!t.is_array() || t.size() != n) {
          throw InputError(
              source, 0,
              "trajectory_timestamps must hold one entry per pose (" + std::to_string(n) + ")");
        }
        for (size_t i = 0; i < n; ++i) {
          if (t[i].is_null()) continue;
          map.trajectory[i].timestamp = t[i].get<double>();
        }
      }
    }
    if (root.contains("vertical")) {
      map.vertical = ReadVertical(root["vertical"], source);
      map.up = map.vertical->up;
    }
    if (root.contains("up")) {
      map.up = ReadUnit(root["up"], source, "up");
      if (map.vertical && (map.up - map.vertical->up).norm() > 1e-12) {
        throw InputError(source, 0, "up and vertical.up disagree");
      }
    }
    if (root.contains("frontier_walls")) {
      const json& walls = root["frontier_walls"];
      if (!walls.is_array()) throw InputError(source, 0, "frontier_walls must be an array");
      for (size_t k = 0; k < walls.size(); ++k) {
        const json& w = walls[k];
        const std::string field = "frontier_walls[" + std::to_string(k) + "]";
        if (!w.is_array() || w.size() != 6) {
          throw InputError(source, 0, field + " must be [ax, ay, az, bx, by, bz]");
        }
        const Segment g{ReadVec(json::array({w[0], w[1], w[2]}), source, field),
                        ReadVec(json::array({w[3], w[4], w[5]}), source, field)};
        map.frontier_walls.push_back(g);
      }
    }
    return map;
  } catch (const json::exception& e) {
    throw InputError(source, 0, std::string("malformed regions file: ") + e.what());
  }
}

}  // namespace internal

FreeSpaceMap ReadRegionsFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open regions file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return RegionsFromJson(ss.str(), path);
  } catch (const json::exception& e) {
    throw InputError(path, 0, std::string("malformed regions file: ") + e.what());
  }
}

// Every option of a build; an unset optional as `unset` ("auto" for what was given, null for
// what a build resolved and did not use).
json OptionsJson(const BuildOptions& o, const json& unset) {
  auto opt = [&](const std::optional<double>& v) { return v ? json(*v) : unset; };
  const FilterOptions& f = o.filters;
  const VerticalOptions& v = o.vertical;
  const ObservedFreeOptions& of = o.observed_free;
  return {{"unknown", ToString(o.unknown)},
          {"body_frame", ToString(o.body_frame)},
          {"seed_spacing", opt(o.seed_spacing)},
          {"box_half_extent", opt(o.box_half_extent)},
          {"k_nearest", o.k_nearest},
          {"max_seeds", o.max_seeds},
          {"num_threads", o.num_threads},
          {"filters",
           {{"statistical_outlier_removal", f.statistical_outlier_removal},
            {"sor_mean_k", f.sor_mean_k},
            {"sor_stddev_mul", f.sor_stddev_mul},
            {"trajectory_filter", f.trajectory_filter},
            {"trajectory_distance", opt(f.trajectory_distance)},
            {"trajectory_centroid_k", f.trajectory_centroid_k},
            {"clearance_filter", f.clearance_filter},
            {"swept_radius", opt(f.swept_radius)}}},
          {"inflation",
           {{"max_iterations", o.inflation.max_iterations},
            {"volume_growth_tolerance", o.inflation.volume_growth_tolerance},
            {"margin", o.inflation.margin},
            {"keep_seed_segment", o.inflation.keep_seed_segment},
            {"seed_clearance_fraction", o.inflation.seed_clearance_fraction},
            {"certificate_tolerance", o.inflation.certificate_tolerance},
            {"round_gap_tolerance", o.inflation.round_gap_tolerance},
            {"mvie_gap_tolerance", o.inflation.mvie.gap_tolerance},
            {"mvie_max_newton_iterations", o.inflation.mvie.max_newton_iterations}}},
          {"observed_free",
           {{"cell_size", opt(of.cell_size)},
            {"relative_depth_noise", of.relative_depth_noise},
            {"noise_sigmas", of.noise_sigmas},
            {"min_ray_stop", opt(of.min_ray_stop)},
            {"swept_radius", of.swept_radius},
            {"field_of_view_deg", of.field_of_view_deg},
            {"max_inferred_viewers", of.max_inferred_viewers},
            {"viewer_spacing", opt(of.viewer_spacing)},
            {"max_range", opt(of.max_range)},
            {"max_blocked_share", of.max_blocked_share},
            {"min_points_per_column", of.min_points_per_column},
            {"num_threads", of.num_threads}}},
          {"vertical",
           {{"up", v.up ? json(Vec(*v.up)) : unset},
            {"floor_height", opt(v.floor_height)},
            {"ceiling_height", opt(v.ceiling_height)},
            {"held_floor_height", v.held_floor_height ? json(*v.held_floor_height) : json()},
            {"held_ceiling_height", v.held_ceiling_height ? json(*v.held_ceiling_height) : json()},
            {"plane_tolerance", opt(v.plane_tolerance)},
            {"height_cap", opt(v.height_cap)},
            {"max_plane_tilt_deg", v.max_plane_tilt_deg},
            {"min_plane_support", v.min_plane_support},
            {"local_heights", v.local_heights},
            {"tile_size", opt(v.tile_size)},
            {"min_tile_support", v.min_tile_support}}}};
}

std::string BuildReportToJson(const BuildReport& r, const BuildOptions& o, const FreeSpaceMap& map,
                              const std::string& inputs_json) {
  json root;
  root["format"] = "navspace.report/1";
  root["inputs"] = json::parse(inputs_json.empty() ? "{}" : inputs_json);
  root["options"] = OptionsJson(o, "auto");
  // The same options as the build resolved them: every length it used a number, the body frame
  // it read the trajectory in; null where it used none (the vertical and observed-free lengths
  // under the free policy, say) and for what it estimates (up, floor and ceiling: "vertical").
  root["resolved"] = OptionsJson(r.options, nullptr);
  root["resolved"]["scale"] = {{"local", r.scale.local},
                               {"spread", r.scale.spread},
                               {"extent", r.scale.extent},
                               {"height", r.scale.height}};
  root["filters"] = {{"input_points", r.filters.input_points},
                     {"removed_non_finite", r.filters.removed_non_finite},
                     {"removed_statistical", r.filters.removed_statistical},
                     {"removed_trajectory", r.filters.removed_trajectory},
                     {"removed_clearance", r.filters.removed_clearance},
                     {"kept_points", r.filters.kept_points}};
  root["body_frame"] = {{"frame", ToString(r.body_frame.frame)},
                        {"source", r.body_frame.source},
                        {"travel_in_body", Vec(r.body_frame.travel_in_body)},
                        {"steady_y", r.body_frame.steady_y},
                        {"steady_z", r.body_frame.steady_z},
                        {"steps", r.body_frame.steps}};
  root["warnings"] = r.warnings;
  root["counts"] = {{"seeds", r.seeds},
                    {"regions", r.regions},
                    {"blocked_seeds", r.blocked_seeds},
                    {"blocked", r.blocked},
                    {"blocked_reasons", r.blocked_reasons},
                    {"adjacency_pairs", r.adjacency_pairs},
                    {"height_limit_faces", r.height_limit_faces},
                    {"consecutive_overlaps", r.consecutive_overlaps},
                    {"consecutive_pairs", r.consecutive_pairs}};
  if (r.unknown == UnknownPolicy::kOccupied) {
    const VerticalEstimate& v = r.vertical;
    const ObservedFreeReport& f = r.observed_free;
    root["vertical"] = VerticalJson(v);
    root["vertical"]["lowest_floor"] = v.LowestFloor();
    root["vertical"]["highest_ceiling"] = v.HighestCeiling();
    root["observed_free"] = {{"cell_size", f.cell_size},
                             {"rays", f.rays},
                             {"rays_blocked", f.rays_blocked},
                             {"rays_too_short", f.rays_too_short},
                             {"distrusted_points", f.distrusted_points},
                             {"rays_distrusted", f.rays_distrusted},
                             {"rays_skipped", f.rays_skipped},
                             {"inferred_observations", f.inferred_observations},
                             {"points_with_inferred_viewers", f.points_with_inferred_viewers},
                             {"candidate_viewers", f.candidate_viewers},
                             {"columns_unsupported", f.columns_unsupported},
                             {"free_columns", f.free_columns},
                             {"free_area", f.free_area},
                             {"unknown_area", f.unknown_area},
                             {"frontier_columns", f.frontier_columns},
                             {"frontier_walls", r.frontier_walls}};
  } else {
    root["vertical"] = {{"up", Vec(r.vertical.up)}, {"up_source", r.vertical.up_source}};
  }
  root["certificate"] = {
      {"certified_regions", r.certified_regions},
      {"regions", r.regions},
      {"violations", r.certificate_violations},
      {"all_certified", r.certified_regions == r.regions},
      {"against",
       r.unknown == UnknownPolicy::kOccupied ? "kept points and frontier walls" : "kept points"}};
  json per_seed = json::array();
  for (const Region& reg : map.regions) {
    per_seed.push_back({{"id", reg.id},
                        {"time_s", reg.time_s},
                        {"iterations", reg.iterations},
                        {"faces", reg.polytope.num_faces()},
                        {"status", ToString(reg.status)}});
  }
  root["timings_s"] = {{"filter", r.filter_s},     {"carve", r.carve_s},
                       {"seeding", r.seeding_s},   {"inflation", r.inflation_s},
                       {"assemble", r.assemble_s}, {"adjacency", r.adjacency_s},
                       {"total", r.total_s},       {"per_region", per_seed}};
  const BuildReport::SeedWork& w = r.seed_work;
  root["seed_work"] = {{"seeds", w.seeds},
                       {"rounds", w.rounds},
                       {"newton_iterations", w.newton_iterations},
                       {"obstacles_tested", w.obstacles_tested},
                       {"inflate_s", w.inflate_s},
                       {"mesh_s", w.mesh_s}};
  return root.dump(1) + "\n";
}

namespace {

// "2 threads", or "2 threads (4 asked, 2 cores)" where more were asked than the cores run.
std::string ThreadsLine(int asked) {
  const int run = internal::ThreadsRun(asked);
  std::string line = std::to_string(run) + (run == 1 ? " thread" : " threads");
  if (run < asked) {
    line += " (" + std::to_string(asked) + " asked, " + std::to_string(run) +
            (run == 1 ? " core)" : " cores)");
  }
  return line;
}

}  // namespace

std::string BuildSummary(const BuildReport& r) {
  std::ostringstream out;
  out.precision(4);
  for (const std::string& w : r.warnings) out << "warning: " << w << "\n";
  if (r.unknown == UnknownPolicy::kOccupied) {
    out << "unknown space occupied: up (" << r.vertical.up.transpose() << ") from "
        << r.vertical.up_source << ", floor " << r.vertical.floor_height
        << (r.vertical.floor_held ? " (held)" : "") << ", ceiling " << r.vertical.ceiling_height
        << (r.vertical.ceiling_held ? " (held)" : "") << " (" << r.vertical.tiles.size()
        << " tiles of " << r.vertical.tile_size << " with their own, ceilings up to "
        << r.vertical.HighestCeiling() << ", floors down to " << r.vertical.LowestFloor() << ", "
        << r.height_limit_faces << " faces under them); seen free " << r.observed_free.free_area
        << " map units^2 in " << r.observed_free.free_columns << " columns, unknown around it "
        << r.observed_free.unknown_area << ", frontier " << r.observed_free.frontier_columns
        << " columns\n";
    const ObservedFreeReport& f = r.observed_free;
    out << "viewing rays: " << f.rays << " (" << f.rays_blocked << " blocked";
    if (f.inferred_observations > 0 || f.candidate_viewers > 0) {
      out << "; viewers inferred by geometry: " << f.inferred_observations << " for "
          << f.points_with_inferred_viewers << " points among " << f.candidate_viewers
          << " viewpoints, " << f.distrusted_points << " points behind a surface distrusted";
    }
    out << ")\n";
  } else {
    out << "unknown space free: up (" << r.vertical.up.transpose() << ") from "
        << r.vertical.up_source << "\n";
  }
  out << "body frame: " << ToString(r.body_frame.frame) << " (" << r.body_frame.source << ")\n";
  out << r.filters.input_points << " points, " << r.filters.kept_points << " kept (statistical -"
      << r.filters.removed_statistical << ", trajectory -" << r.filters.removed_trajectory
      << ", clearance -" << r.filters.removed_clearance << ")\n"
      << r.seeds << " seeds every " << r.options.seed_spacing.value_or(0.0)
      << " map units (scale: local " << r.scale.local << ", spread " << r.scale.spread
      << "), box half-extent " << r.options.box_half_extent.value_or(0.0) << "\n"
      << r.regions << " regions, " << r.blocked_seeds << " seeds blocked, " << r.adjacency_pairs
      << " adjacent pairs, consecutive overlap " << r.consecutive_overlaps << "/"
      << r.consecutive_pairs << "\n"
      << "certificate: " << r.certified_regions << "/" << r.regions << " regions certified, "
      << r.certificate_violations << " violations\n"
      << "time: " << 1e3 * r.total_s << " ms total (filter " << 1e3 * r.filter_s << ", carve "
      << 1e3 * r.carve_s << ", seeding " << 1e3 * r.seeding_s << ", inflation and mesh "
      << 1e3 * r.inflation_s << ", assemble " << 1e3 * r.assemble_s << ", adjacency "
      << 1e3 * r.adjacency_s << ") on " << ThreadsLine(r.options.num_threads) << "\n";
  return out.str();
}

}  // namespace navspace
