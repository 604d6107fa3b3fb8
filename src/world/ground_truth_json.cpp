// GroundTruth <-> JSON. nlohmann-json stays private to this file.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "navspace/core/error.h"
#include "navspace/world/ground_truth.h"

namespace navspace {
namespace {

using Json = nlohmann::json;
constexpr const char* kFormat = "navspace.truth/1";

Json ToJson2(const Vec2& v) { return Json::array({v.x(), v.y()}); }

Json PolygonsToJson(const std::vector<Polygon2>& polys) {
  Json out = Json::array();
  for (const Polygon2& poly : polys) {
    Json p = Json::array();
    for (const Vec2& v : poly) p.push_back(ToJson2(v));
    out.push_back(p);
  }
  return out;
}

/// Reads fields with errors that name the source, the field path and the rule.
class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& reason) const { throw InputError(source_, 0, reason); }

  const Json& Field(const Json& obj, const std::string& key, const std::string& path) const {
    if (!obj.is_object()) Fail(path + " must be an object");
    auto it = obj.find(key);
    if (it == obj.end()) Fail("missing field '" + Join(path, key) + "'");
    return *it;
  }

  double Number(const Json& v, const std::string& path) const {
    if (!v.is_number()) Fail("field '" + path + "' must be a number, got " + v.type_name());
    const double d = v.get<double>();
    if (!std::isfinite(d)) Fail("field '" + path + "' is not finite");
    return d;
  }

  int Integer(const Json& v, const std::string& path) const {
    if (!v.is_number_integer()) Fail("field '" + path + "' must be an integer");
    return v.get<int>();
  }

  bool Boolean(const Json& v, const std::string& path) const {
    if (!v.is_boolean()) Fail("field '" + path + "' must be true or false");
    return v.get<bool>();
  }

  const Json& Array(const Json& v, const std::string& path) const {
    if (!v.is_array()) Fail("field '" + path + "' must be an array, got " + v.type_name());
    return v;
  }

  Vec2 Point2(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 2) Fail("field '" + path + "' must be an array [x, y]");
    return Vec2(Number(v[0], path + "[0]"), Number(v[1], path + "[1]"));
  }

  std::vector<Polygon2> Polygons(const Json& v, const std::string& path) const {
    std::vector<Polygon2> out;
    for (size_t i = 0; i < Array(v, path).size(); ++i) {
      const std::string pi = path + "[" + std::to_string(i) + "]";
      const Json& poly = Array(v[i], pi);
      Polygon2 p;
      for (size_t j = 0; j < poly.size(); ++j) {
        p.push_back(Point2(poly[j], pi + "[" + std::to_string(j) + "]"));
      }
      out.push_back(std::move(p));
    }
    return out;
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string source_;
};

long LineOfByte(const std::string& text, size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + byte, '\n'));
}

}  // namespace

std::string GroundTruthToJson(const GroundTruth& truth) {
  Json j;
  j["format"] = kFormat;
  j["name"] = truth.name;
  j["units"] = "m";
  j["floor_z"] = truth.floor_z;
  j["ceiling_z"] = truth.ceiling_z;
  j["outer_boundaries"] = PolygonsToJson(truth.outer_boundaries);
  j["obstacles"] = PolygonsToJson(truth.obstacles);
  Json walls = Json::array();
  for (const WallSegment& w : truth.walls) {
    walls.push_back({{"a", ToJson2(w.a)},
                     {"b", ToJson2(w.b)},
                     {"area", w.area},
                     {"outer", w.outer},
                     {"band_depth", w.band_depth}});
  }
  j["walls"] = walls;
  if (!truth.ceiling_zones.empty()) {
    Json zones = Json::array();
    for (const CeilingZone& z : truth.ceiling_zones) {
      zones.push_back({{"area", PolygonsToJson({z.area})[0]}, {"ceiling_z", z.ceiling_z}});
    }
    j["ceiling_zones"] = zones;
  }
  if (!truth.map_from_world.isApprox(Eigen::Isometry3d::Identity(), 0.0)) {
    Json R = Json::array();
    for (int i = 0; i < 3; ++i) {
      R.push_back(
          Json::array({truth.map_from_world.linear()(i, 0), truth.map_from_world.linear()(i, 1),
                       truth.map_from_world.linear()(i, 2)}));
    }
    const Vec3 t = truth.map_from_world.translation();
    j["map_from_world"] = {{"rotation", R}, {"translation", Json::array({t.x(), t.y(), t.z()})}};
  }
  return j.dump(1) + "\n";
}

GroundTruth GroundTruthFromJson(const std::string& text, const std::string& source_name) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw InputError(source_name, LineOfByte(text, e.byte > 0 ? e.byte - 1 : 0),
                     std::string("invalid JSON: ") + e.what());
  } catch (const Json::exception& e) {  // out_of_range: a number beyond the doubles
    throw InputError(source_name, 0, std::string("invalid JSON: ") + e.what());
  }
  const Reader r(source_name);
  if (!j.is_object()) r.Fail("top level must be a JSON object");
  const Json& format = r.Field(j, "format", "");
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    r.Fail("field 'format' = " + format.dump() + ": expected \"" + kFormat + "\"");
  }
  GroundTruth truth;
  if (j.contains("name")) {
    if (!j["name"].is_string()) r.Fail("field 'name' must be a string");
    truth.name = j["name"].get<std::string>();
  }
  truth.floor_z = r.Number(r.Field(j, "floor_z", ""), "floor_z");
  truth.ceiling_z = r.Number(r.Field(j, "ceiling_z", ""), "ceiling_z");
  truth.outer_boundaries = r.Polygons(r.Field(j, "outer_boundaries", ""), "outer_boundaries");
  if (j.contains("obstacles")) truth.obstacles = r.Polygons(j["obstacles"], "obstacles");
  const Json& walls = r.Array(r.Field(j, "walls", ""), "walls");
  for (size_t i = 0; i < walls.size(); ++i) {
    const std::string p = "walls[" + std::to_string(i) + "]";
    const Json& w = walls[i];
    WallSegment s;
    s.a = r.Point2(r.Field(w, "a", p), p + ".a");
    s.b = r.Point2(r.Field(w, "b", p), p + ".b");
    s.area = r.Integer(r.Field(w, "area", p), p + ".area");
    s.outer = r.Boolean(r.Field(w, "outer", p), p + ".outer");
    s.band_depth = r.Number(r.Field(w, "band_depth", p), p + ".band_depth");
    truth.walls.push_back(s);
  }
  if (j.contains("ceiling_zones")) {
    const Json& zones = r.Array(j["ceiling_zones"], "ceiling_zones");
    for (size_t i = 0; i < zones.size(); ++i) {
      const std::string p = "ceiling_zones[" + std::to_string(i) + "]";
      CeilingZone z;
      z.area = r.Polygons(Json::array({r.Field(zones[i], "area", p)}), p + ".area")[0];
      z.ceiling_z = r.Number(r.Field(zones[i], "ceiling_z", p), p + ".ceiling_z");
      truth.ceiling_zones.push_back(std::move(z));
    }
  }
  if (j.contains("map_from_world")) {
    const Json& m = j["map_from_world"];
    const Json& R = r.Array(r.Field(m, "rotation", "map_from_world"), "map_from_world.rotation");
    const Json& t =
        r.Array(r.Field(m, "translation", "map_from_world"), "map_from_world.translation");
    if (R.size() != 3 || t.size() != 3) r.Fail("map_from_world: a 3 x 3 rotation and 3 numbers");
    for (int i = 0; i < 3; ++i) {
      const std::string row = "map_from_world.rotation[" + std::to_string(i) + "]";
      if (!R[i].is_array() || R[i].size() != 3) r.Fail(row + " must hold 3 numbers");
      for (int k = 0; k < 3; ++k) {
        truth.map_from_world.matrix()(i, k) = r.Number(R[i][k], row);
      }
      truth.map_from_world.matrix()(i, 3) = r.Number(t[i], "map_from_world.translation");
    }
  }
  truth.Validate(source_name);
  truth.UpdateBounds();
  return truth;
}

}  // namespace navspace
