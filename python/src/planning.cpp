// The planning half of the module: the region index (vectorised point and segment queries), the
// region graph and its planner, and the incremental builder.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "convert.h"
#include "module_internal.h"
#include "navspace/core/error.h"
#include "navspace/output/export.h"
#include "navspace/pipeline/incremental_builder.h"
#include "navspace/planning/region_graph.h"
#include "navspace/planning/region_index.h"

namespace navspace::python {

namespace {

// f(point) for one point or each row of an (N, 3) array, the GIL released over the loop.
template <typename Out, typename F>
py::object Map1(py::handle x, const char* what, F f) {
  const Queries q = ToQueries(x, what);
  if (q.single) return py::cast(f(q.points[0]));
  py::array_t<Out> out(static_cast<py::ssize_t>(q.points.size()));
  Out* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (size_t i = 0; i < q.points.size(); ++i) o[i] = f(q.points[i]);
  }
  return std::move(out);
}

// f(p, q) for two points or the rows of two (N, 3) arrays of the same N.
template <typename Out, typename F>
py::object Map2(py::handle p, py::handle q, F f) {
  const Queries a = ToQueries(p, "p");
  const Queries b = ToQueries(q, "q");
  if (a.single != b.single || a.points.size() != b.points.size()) {
    throw InputError("p and q: expected two points (3,) or two (N, 3) arrays of the same N, got " +
                     std::to_string(a.points.size()) + " and " + std::to_string(b.points.size()) +
                     " rows");
  }
  if (a.single) return py::cast(f(a.points[0], b.points[0]));
  py::array_t<Out> out(static_cast<py::ssize_t>(a.points.size()));
  Out* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (size_t i = 0; i < a.points.size(); ++i) o[i] = f(a.points[i], b.points[i]);
  }
  return std::move(out);
}

// Status names for code to compare ("solved", "start_outside", ...); RegionPath.message and
// repr carry the sentence.
const char* StatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kStartOutside:
      return "start_outside";
    case PlanStatus::kGoalOutside:
      return "goal_outside";
    case PlanStatus::kNoPath:
      return "no_path";
  }
  return "no_path";
}

std::shared_ptr<RegionIndex> MakeIndex(const Map& map, double robot_radius,
                                       std::optional<double> cell_size, long max_cells,
                                       std::shared_ptr<const RegionIndex> previous = nullptr) {
  RegionIndexOptions o;
  o.robot_radius = robot_radius;
  o.cell_size = cell_size;
  o.max_cells = max_cells;
  py::gil_scoped_release release;
  if (previous) return std::make_shared<RegionIndex>(map.map.regions, o, *previous);
  return std::make_shared<RegionIndex>(map.map.regions, o);
}

void BindIndex(py::module_& m) {
  py::class_<RegionIndex, std::shared_ptr<RegionIndex>>(
      m, "RegionIndex",
      "Point and segment queries on the union of a map's regions eroded by the robot's radius "
      "(planning/region_index.h). Each query takes one point (3,) or an (N, 3) array and answers "
      "a scalar or an (N,) array; a non-finite point is in no region. Thread safe.")
      .def(py::init(&MakeIndex), py::arg("map"), py::arg("robot_radius") = 0.0,
           py::arg("cell_size") = py::none(), py::arg("max_cells") = 1L << 21,
           py::arg("previous") = py::none(),
           "Erodes every region by robot_radius (a sphere robot becomes a point). previous: the "
           "index of an earlier step of a live map, whose work for unchanged regions is taken "
           "over (the same index as without it).")
      .def_property_readonly("num_reused", &RegionIndex::num_reused,
                             "Regions whose grid cells were taken over from previous.")
      .def("__len__", &RegionIndex::size)
      .def_property_readonly("num_usable", &RegionIndex::num_usable,
                             "Regions with an interior after erosion.")
      .def_property_readonly("robot_radius", &RegionIndex::robot_radius)
      .def_property_readonly("cell_size", &RegionIndex::cell_size)
      .def_property_readonly(
          "bounds",
          [](const RegionIndex& i) {
            return FromPoints({i.bounds().min(), i.bounds().max()});
          },
          "(2, 3) lower and upper corner of the grid.")
      .def(
          "eroded",
          [](const RegionIndex& idx, int i) {
            if (i < 0 || i >= idx.size()) {
              throw InputError("eroded: region " + std::to_string(i) + " out of range [0, " +
                               std::to_string(idx.size()) + ")");
            }
            return py::make_tuple(FacesOf(idx.eroded(i)), OffsetsOf(idx.eroded(i)));
          },
          py::arg("i"), "(A, b) of region i eroded by the robot radius.")
      .def(
          "find",
          [](const RegionIndex& idx, py::handle x) {
            return Map1<std::int32_t>(x, "x", [&](const Vec3& p) { return idx.Find(p); });
          },
          py::arg("x"), "A region holding x (deepest first), or -1.")
      .def(
          "contains",
          [](const RegionIndex& idx, py::handle x) {
            return Map1<bool>(x, "x", [&](const Vec3& p) { return idx.Contains(p); });
          },
          py::arg("x"), "True where x lies in the union of the eroded regions.")
      .def(
          "clearance",
          [](const RegionIndex& idx, py::handle x) {
            return Map1<double>(x, "x", [&](const Vec3& p) { return idx.Clearance(p); });
          },
          py::arg("x"),
          "A certified lower bound on the clearance (inside: depth; outside: minus a lower bound "
          "on the distance to the union).")
      .def(
          "nearest",
          [](const RegionIndex& idx, py::handle x) -> py::object {
            const Queries q = ToQueries(x, "x");
            if (q.single) {
              const NearestRegion n = idx.Nearest(q.points[0]);
              return py::make_tuple(n.region, n.distance);
            }
            py::array_t<std::int32_t> region(static_cast<py::ssize_t>(q.points.size()));
            py::array_t<double> distance(static_cast<py::ssize_t>(q.points.size()));
            std::int32_t* r = region.mutable_data();
            double* d = distance.mutable_data();
            {
              py::gil_scoped_release release;
              for (size_t i = 0; i < q.points.size(); ++i) {
                const NearestRegion n = idx.Nearest(q.points[i]);
                r[i] = n.region;
                d[i] = n.distance;
              }
            }
            return py::make_tuple(region, distance);
          },
          py::arg("x"), "(region, exact distance) of the nearest eroded region; 0 inside.")
      .def(
          "segment_inside",
          [](const RegionIndex& idx, py::handle p, py::handle q) {
            return Map2<bool>(
                p, q, [&](const Vec3& a, const Vec3& b) { return idx.SegmentInside(a, b); });
          },
          py::arg("p"), py::arg("q"), "True where the whole segment p-q lies in the union (exact).")
      .def(
          "cover",
          [](const RegionIndex& idx, py::handle p, py::handle q) {
            return Map2<double>(p, q, [&](const Vec3& a, const Vec3& b) {
              const SegmentCover c = idx.Cover(a, b);
              return c.start_inside ? c.t : std::numeric_limits<double>::quiet_NaN();
            });
          },
          py::arg("p"), py::arg("q"),
          "Largest t with p + [0, t] (q - p) inside the union; NaN where p itself is outside.")
      .def("__repr__", [](const RegionIndex& i) {
        return "<navspace.RegionIndex of " + std::to_string(i.size()) + " regions, radius " +
               std::to_string(i.robot_radius()) + ">";
      });
}

void BindGraph(py::module_& m) {
  py::class_<RegionPath>(m, "RegionPath", "A path through the regions (planning/region_graph.h).")
      .def_property_readonly(
          "status", [](const RegionPath& p) { return StatusName(p.status); },
          "'solved', 'start_outside', 'goal_outside' or 'no_path'.")
      .def_property_readonly("solved", &RegionPath::solved)
      .def_readonly("regions", &RegionPath::regions, "Regions visited, the start's first.")
      .def_property_readonly(
          "waypoints", [](const RegionPath& p) { return FromPoints(p.waypoints); },
          "(K, 3) start, overlap points or shortcut corners, goal.")
      .def_readonly("length", &RegionPath::length)
      .def_readonly("message", &RegionPath::message)
      .def_property_readonly(
          "nearest_region", [](const RegionPath& p) { return p.nearest.region; },
          "For a start or goal outside: the nearest region.")
      .def_property_readonly("nearest_distance",
                             [](const RegionPath& p) { return p.nearest.distance; })
      .def("__bool__", &RegionPath::solved)
      .def("__repr__", [](const RegionPath& p) {
        return std::string("<navspace.RegionPath ") + ToString(p.status) + ", " +
               std::to_string(p.waypoints.size()) + " waypoints, length " +
               std::to_string(p.length) + ">";
      });

  py::class_<RegionGraph, std::shared_ptr<RegionGraph>>(
      m, "RegionGraph",
      "Regions as nodes, overlaps as edges with a point deep inside each; plan() runs A* and "
      "returns a path whose every piece lies in one region.")
      .def(py::init([](const Map& map, std::shared_ptr<RegionIndex> index) {
             py::gil_scoped_release release;
             return std::make_shared<RegionGraph>(map.map, std::move(index));
           }),
           py::arg("map"), py::arg("index"), "The index must be built from this map.")
      .def(py::init([](const Map& map, double robot_radius) {
             std::shared_ptr<RegionIndex> index =
                 MakeIndex(map, robot_radius, std::nullopt, 1L << 21);
             py::gil_scoped_release release;
             return std::make_shared<RegionGraph>(map.map, std::move(index));
           }),
           py::arg("map"), py::kw_only(), py::arg("robot_radius") = 0.0)
      .def(
          "update",
          [](RegionGraph& g, const Map& map, std::shared_ptr<RegionIndex> index) {
            py::gil_scoped_release release;
            const RegionGraphUpdate u = g.Update(map.map, std::move(index));
            return std::make_pair(u.reused_pairs, u.computed_pairs);
          },
          py::arg("map"), py::arg("index"),
          "In place, for the map after an incremental step (and its index): the overlaps of pairs "
          "of unchanged regions are taken over. Returns (pairs taken over, pairs computed).")
      .def_property_readonly("num_nodes", &RegionGraph::num_nodes)
      .def_property_readonly("num_edges", &RegionGraph::num_edges)
      .def_property_readonly(
          "index", [](const RegionGraph& g) { return &g.index(); },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "edges",
          [](const RegionGraph& g) {
            py::array_t<std::int32_t> a({static_cast<py::ssize_t>(g.num_edges()), py::ssize_t{2}});
            for (int i = 0; i < g.num_edges(); ++i) {
              a.mutable_data()[2 * i] = g.overlaps()[i].a;
              a.mutable_data()[2 * i + 1] = g.overlaps()[i].b;
            }
            return a;
          },
          "(E, 2) region pairs a < b whose eroded polytopes overlap.")
      .def_property_readonly(
          "edge_points",
          [](const RegionGraph& g) {
            Points p;
            for (const RegionOverlap& o : g.overlaps()) p.push_back(o.point);
            return FromPoints(p);
          },
          "(E, 3) a point deep inside each overlap (its Chebyshev centre).")
      .def_property_readonly(
          "edge_radii",
          [](const RegionGraph& g) {
            py::array_t<double> a(g.num_edges());
            for (int i = 0; i < g.num_edges(); ++i) a.mutable_data()[i] = g.overlaps()[i].radius;
            return a;
          },
          "(E,) radius of the largest ball about each edge point inside both regions.")
      .def_property_readonly(
          "components",
          [](const RegionGraph& g) {
            const std::vector<int>& c = g.components();
            py::array_t<std::int32_t> a(static_cast<py::ssize_t>(c.size()));
            for (size_t i = 0; i < c.size(); ++i) a.mutable_data()[i] = c[i];
            return a;
          },
          "(N,) connected component of each region.")
      .def(
          "plan",
          [](const RegionGraph& g, py::handle start, py::handle goal, bool shortcut) {
            const Vec3 s = ToVec3(start, "start");
            const Vec3 t = ToVec3(goal, "goal");
            RegionPlanOptions o;
            o.shortcut = shortcut;
            py::gil_scoped_release release;
            return g.Plan(s, t, o);
          },
          py::arg("start"), py::arg("goal"), py::arg("shortcut") = true,
          "A* from the start's region to the goal's. A start or goal outside is a status, not "
          "an exception.");

  m.def(
      "plan",
      [](const Map& map, py::handle start, py::handle goal, double robot_radius, bool shortcut) {
        const Vec3 s = ToVec3(start, "start");
        const Vec3 t = ToVec3(goal, "goal");
        std::shared_ptr<RegionIndex> index = MakeIndex(map, robot_radius, std::nullopt, 1L << 21);
        RegionPlanOptions o;
        o.shortcut = shortcut;
        py::gil_scoped_release release;
        const RegionGraph graph(map.map, std::move(index));
        return graph.Plan(s, t, o);
      },
      py::arg("map"), py::arg("start"), py::arg("goal"), py::kw_only(),
      py::arg("robot_radius") = 0.0, py::arg("shortcut") = true,
      "One path through the regions (builds the index and graph: keep a RegionGraph to plan "
      "again).");
}

void BindIncremental(py::module_& m) {
  py::class_<IncrementalBuilder::Update>(m, "IncrementalUpdate", "What one add() changed.")
      .def_readonly("built", &IncrementalBuilder::Update::built,
                    "False while the first keyframes are gathered.")
      .def_readonly("new_regions", &IncrementalBuilder::Update::new_regions)
      .def_readonly("changed_regions", &IncrementalBuilder::Update::changed_regions)
      .def_readonly("reused", &IncrementalBuilder::Update::reused)
      .def_readonly("replayed", &IncrementalBuilder::Update::replayed,
                    "Of the reused and changed regions, those whose new points or walls in reach "
                    "a replay of the inflation showed to change nothing (not inflated again).")
      .def_readonly("structure_changed", &IncrementalBuilder::Update::structure_changed,
                    "True where up, floor, ceiling or a tile's heights moved since the last "
                    "build (every region's floor and ceiling faces may have moved).")
      .def_readonly("time_s", &IncrementalBuilder::Update::time_s);

  py::class_<IncrementalBuilder>(
      m, "IncrementalBuilder",
      "Free space for a robot that is still mapping: add keyframes and their points as they "
      "arrive (pipeline/incremental_builder.h). The auto lengths are fixed from the first "
      "warmup_keyframes keyframes.")
      .def(py::init<BuildOptions, int>(), py::arg("options"),
           py::arg("warmup_keyframes") = IncrementalBuilder::kDefaultWarmupKeyframes)
      .def(
          "add",
          [](IncrementalBuilder& b, py::handle poses, py::handle points, py::handle observations) {
            const Trajectory traj = ToTrajectory(poses, "poses");
            const Points pts = ToPoints(points, "points");
            const std::vector<Observation> obs = ToObservations(observations);
            py::gil_scoped_release release;
            return b.Add(traj, pts, obs);
          },
          py::arg("poses"), py::arg("points"), py::arg("observations") = py::none(),
          "Appends poses (a Trajectory or (N, 3) positions), points (M, 3) and observations "
          "(K, 2) rows (pose, point) indexing everything added so far.")
      .def(
          "add_keyframe",
          [](IncrementalBuilder& b, py::handle pose, py::handle points,
             const std::vector<int>& seen_again) {
            const Trajectory traj = ToTrajectory(pose, "pose");
            if (traj.size() != 1)
              throw InputError("add_keyframe: one pose, got " + std::to_string(traj.size()));
            const Points pts = ToPoints(points, "points");
            py::gil_scoped_release release;
            return b.AddKeyframe(traj.front(), pts, seen_again);
          },
          py::arg("pose"), py::arg("points"), py::arg("seen_again") = std::vector<int>(),
          "One keyframe: its pose (a one-pose Trajectory or a (1, 3) position), the points it saw "
          "first, the indices of earlier points it saw again.")
      .def_property_readonly("built", &IncrementalBuilder::built)
      .def_property_readonly(
          "options", &IncrementalBuilder::options,
          "The options of the last build: auto lengths fixed at the first, and the "
          "up held from the build before (if one was held).")
      .def_property_readonly(
          "map",
          [](const IncrementalBuilder& b) {
            Map map;
            map.map = b.map();
            if (b.built()) map.report = b.report();
            map.options = b.options();
            return map;
          },
          "The map so far (a copy).")
      .def_property_readonly("points",
                             [](const IncrementalBuilder& b) { return FromPoints(b.points()); })
      .def_property_readonly("trajectory", &IncrementalBuilder::trajectory);
}

void BindExports(py::module_& m) {
  py::class_<OccupancyGrid>(m, "OccupancyGrid",
                            "A 2-D occupancy grid looking along the map's up, nav_msgs semantics "
                            "(output/export.h): 0 free, 100 occupied, -1 unknown.")
      .def_property_readonly(
          "cells",
          [](const OccupancyGrid& g) {
            py::array_t<std::int8_t> a(
                {static_cast<py::ssize_t>(g.height), static_cast<py::ssize_t>(g.width)});
            std::copy(g.cells.begin(), g.cells.end(), a.mutable_data());
            return a;
          },
          "(height, width) int8, row 0 the lowest grid y (nav_msgs order; flip for an image).")
      .def_readonly("resolution", &OccupancyGrid::resolution)
      .def_property_readonly(
          "origin", [](const OccupancyGrid& g) { return py::make_tuple(g.origin_x, g.origin_y); },
          "Grid x, y of the lower-left corner (map_server's origin).")
      .def_property_readonly(
          "rotation",
          [](const OccupancyGrid& g) {
            py::array_t<double> a({py::ssize_t{3}, py::ssize_t{3}});
            for (int i = 0; i < 3; ++i) {
              for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = g.rotation(i, k);
            }
            return a;
          },
          "Rows: the grid frame's x, y, z (= up) in the map frame.")
      .def_property_readonly(
          "band", [](const OccupancyGrid& g) { return py::make_tuple(g.band_min, g.band_max); })
      .def_property_readonly(
          "obstacle_heights",
          [](const OccupancyGrid& g) { return py::make_tuple(g.obstacle_min, g.obstacle_max); })
      .def_readonly("robot_radius", &OccupancyGrid::robot_radius)
      .def_readonly("free_cells", &OccupancyGrid::free_cells)
      .def_readonly("occupied_cells", &OccupancyGrid::occupied_cells)
      .def(
          "cell_centre",
          [](const OccupancyGrid& g, int col, int row, double h) {
            return FromVec3(g.CellCentre(col, row, h));
          },
          py::arg("col"), py::arg("row"), py::arg("height"),
          "Map-frame centre of a cell at a height along up.")
      .def(
          "write",
          [](const OccupancyGrid& g, py::handle dir, const std::string& name) {
            const std::string d = ToPath(dir);
            py::gil_scoped_release release;
            return WriteOccupancyGrid(g, d, name);
          },
          py::arg("dir"), py::arg("name") = "map",
          "NAME.pgm, NAME.yaml (ROS map_server, Nav2) and NAME.json into dir (which must exist).");

  m.def(
      "occupancy_grid",
      [](const Map& map, double robot_radius, std::optional<double> resolution,
         std::optional<std::pair<double, double>> band,
         std::optional<std::pair<double, double>> obstacle_heights, long max_cells) {
        OccupancyGridOptions o;
        o.robot_radius = robot_radius;
        o.resolution = resolution;
        if (band) o.band_min = band->first, o.band_max = band->second;
        if (obstacle_heights) {
          o.obstacle_min = obstacle_heights->first;
          o.obstacle_max = obstacle_heights->second;
        }
        o.max_cells = max_cells;
        py::gil_scoped_release release;
        return ComputeOccupancyGrid(map.map, o);
      },
      py::arg("map"), py::kw_only(), py::arg("robot_radius") = 0.0,
      py::arg("resolution") = py::none(), py::arg("band") = py::none(),
      py::arg("obstacle_heights") = py::none(), py::arg("max_cells") = 100000000L,
      "The map as a 2-D occupancy grid (navspace export --format occupancy-grid): free where "
      "the robot, anywhere on the cell and at any height of the band, lies in a region; "
      "occupied where a kept point lies within the obstacle heights; unknown elsewhere.");
  m.def(
      "regions_obj",
      [](const Map& map, const std::string& mtl) { return RegionsToObj(map.map, mtl); },
      py::arg("map"), py::arg("mtl_name") = "regions.mtl",
      "Every region as its own OBJ object (text).");
  m.def(
      "region_graph_json",
      [](const Map& map, const RegionGraph& graph) {
        const std::string text = RegionGraphToJson(map.map, graph);
        return py::module_::import("json").attr("loads")(text);
      },
      py::arg("map"), py::arg("graph"),
      "The overlap graph for visualisers (navspace.graph/1) as a dict.");
}

}  // namespace

void BindPlanning(py::module_& m) {
  BindIndex(m);
  BindGraph(m);
  BindIncremental(m);
  BindExports(m);
}

}  // namespace navspace::python
