// The navspace Python module (navspace._navspace): readers, build options, the build, maps and
// their folders, the built-in worlds and the evaluation. The planning types are bound in
// planning.cpp. The package navspace/__init__.py adds keyword options and re-exports these.
//
// Conventions: points are (N, 3) float64 arrays; a function of states takes one (3,) point or an
// (N, 3) array and answers a scalar or an (N,) array; every long call releases the GIL; C++
// errors become the Python exceptions registered here, with the same messages.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>
#include <vector>

#include "convert.h"
#include "module_internal.h"
#include "navspace/core/error.h"
#include "navspace/core/map_scale.h"
#include "navspace/evaluation/metrics.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/output/map_files.h"
#include "navspace/output/map_folder.h"
#include "navspace/pipeline/build.h"
#include "navspace/world/synthetic_world.h"

namespace navspace::python {

// ---- Conversions -------------------------------------------------------------------------------

namespace {

std::string ShapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(a.shape(i));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

DoubleArray AsDoubles(py::handle object, const char* what) {
  if (object.is_none()) throw InputError(std::string(what) + ": got None, expected an array");
  DoubleArray a = DoubleArray::ensure(object);
  if (!a) {
    PyErr_Clear();
    throw InputError(std::string(what) + ": expected an array of numbers, got " +
                     std::string(py::str(py::type::of(object).attr("__name__"))));
  }
  return a;
}

}  // namespace

Points ToPoints(py::handle object, const char* what) {
  const DoubleArray a = AsDoubles(object, what);
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw InputError(std::string(what) + ": expected an (N, 3) array, got shape " + ShapeOf(a));
  }
  Points points(static_cast<size_t>(a.shape(0)));
  for (size_t i = 0; i < points.size(); ++i) points[i] = Vec3(a.data() + 3 * i);
  return points;
}

Vec3 ToVec3(py::handle object, const char* what) {
  const DoubleArray a = AsDoubles(object, what);
  if (a.size() != 3 || a.ndim() > 2 || (a.ndim() == 2 && a.shape(0) != 1)) {
    throw InputError(std::string(what) + ": expected a point (3,), got shape " + ShapeOf(a));
  }
  return Vec3(a.data()[0], a.data()[1], a.data()[2]);
}

Queries ToQueries(py::handle object, const char* what) {
  const DoubleArray a = AsDoubles(object, what);
  Queries q;
  if (a.ndim() == 1 && a.shape(0) == 3) {
    q.single = true;
    q.points = {Vec3(a.data()[0], a.data()[1], a.data()[2])};
    return q;
  }
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw InputError(std::string(what) + ": expected a point (3,) or an (N, 3) array, got shape " +
                     ShapeOf(a));
  }
  q.points.resize(static_cast<size_t>(a.shape(0)));
  for (size_t i = 0; i < q.points.size(); ++i) q.points[i] = Vec3(a.data() + 3 * i);
  return q;
}

py::array_t<double> FromPoints(const Points& points) {
  py::array_t<double> a({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  if (!points.empty()) std::memcpy(a.mutable_data(), points.data(), points.size() * sizeof(Vec3));
  return a;
}

py::array_t<double> FromVec3(const Vec3& v) {
  py::array_t<double> a(3);
  std::memcpy(a.mutable_data(), v.data(), sizeof(Vec3));
  return a;
}

py::array_t<double> FacesOf(const Polytope& P) {
  py::array_t<double> a({static_cast<py::ssize_t>(P.num_faces()), py::ssize_t{3}});
  for (int i = 0; i < P.num_faces(); ++i) {
    for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = P.A()(i, k);
  }
  return a;
}

py::array_t<double> OffsetsOf(const Polytope& P) {
  py::array_t<double> a(static_cast<py::ssize_t>(P.num_faces()));
  for (int i = 0; i < P.num_faces(); ++i) a.mutable_data()[i] = P.b()(i);
  return a;
}

Trajectory PosesOfPositions(py::handle positions, const char* what) {
  const Points p = ToPoints(positions, what);
  Trajectory t(p.size());
  for (size_t i = 0; i < p.size(); ++i) t[i].position = p[i];
  return t;
}

Trajectory ToTrajectory(py::handle object, const char* what) {
  if (py::isinstance<Trajectory>(object)) return object.cast<const Trajectory&>();
  return PosesOfPositions(object, what);
}

std::vector<Observation> ToObservations(py::handle object) {
  std::vector<Observation> out;
  if (object.is_none()) return out;
  auto o = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!o || o.ndim() != 2 || o.shape(1) != 2) {
    PyErr_Clear();
    throw InputError("observations: expected an (M, 2) integer array (pose, point)");
  }
  out.resize(static_cast<size_t>(o.shape(0)));
  for (size_t i = 0; i < out.size(); ++i) out[i] = {o.data()[2 * i], o.data()[2 * i + 1]};
  return out;
}

std::string ToPath(py::handle object) {
  return py::str(py::module_::import("os").attr("fspath")(object));
}

// ---- Exceptions --------------------------------------------------------------------------------

namespace {

PyObject* g_input_error = nullptr;
PyObject* g_input_file_error = nullptr;
PyObject* g_option_error = nullptr;
PyObject* g_output_error = nullptr;

PyObject* NewException(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("navspace.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

// Raises `type` with `message` and the given attributes on the instance.
void Raise(PyObject* type, const std::string& message,
           std::initializer_list<std::pair<const char*, py::object>> attributes) {
  py::object instance = py::reinterpret_borrow<py::object>(type)(message);
  for (const auto& [name, value] : attributes) instance.attr(name) = value;
  PyErr_SetObject(type, instance.ptr());
}

void TranslateErrors(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    // A file that cannot be opened is an OSError as well (FileNotFoundError's kin).
    const bool file_error = e.reason().rfind("cannot open", 0) == 0 ||
                            e.reason().rfind("cannot read", 0) == 0 ||
                            e.reason().rfind("no such", 0) == 0 ||
                            e.reason().find("does not exist") != std::string::npos;
    Raise(file_error ? g_input_file_error : g_input_error, e.what(),
          {{"file", py::str(e.file())},
           {"line", py::int_(e.line())},
           {"reason", py::str(e.reason())}});
  } catch (const OptionError& e) {
    Raise(g_option_error, e.what(), {{"field", py::str(e.field())}});
  } catch (const OutputError& e) {
    Raise(g_output_error, e.what(), {{"path", py::str(e.path())}});
  }
}

}  // namespace

// ---- Options -----------------------------------------------------------------------------------

namespace {

// Binds public fields and keeps their names in the class attribute `_fields` (the package's
// keyword handling and repr use it).
template <typename T>
class Options {
 public:
  Options(py::module_& m, const char* name, const char* doc) : c_(m, name, doc) {
    c_.def(py::init<>());
    c_.def("validate", &T::Validate, "Raises OptionError naming field, value and rule.");
  }
  template <typename F>
  Options& field(const char* name, F T::*member, const char* doc) {
    c_.def_readwrite(name, member, doc);
    names_.emplace_back(name);
    return *this;
  }
  template <typename Get, typename Set>
  Options& property(const char* name, Get get, Set set, const char* doc) {
    c_.def_property(name, get, set, doc);
    names_.emplace_back(name);
    return *this;
  }
  py::class_<T>& done() {
    c_.attr("_fields") = py::tuple(py::cast(names_));
    return c_;
  }

 private:
  py::class_<T> c_;
  std::vector<std::string> names_;
};

void BindOptions(py::module_& m) {
  Options<FilterOptions>(m, "FilterOptions",
                         "Which map points are obstacles (filtering/filters.h).")
      .field("statistical_outlier_removal", &FilterOptions::statistical_outlier_removal, "On/off.")
      .field("sor_mean_k", &FilterOptions::sor_mean_k, "Neighbours, [1, 1000].")
      .field("sor_stddev_mul", &FilterOptions::sor_stddev_mul, "Standard deviations, > 0.")
      .field("trajectory_filter", &FilterOptions::trajectory_filter, "On/off.")
      .field("trajectory_distance", &FilterOptions::trajectory_distance,
             "Map units; None: auto, 3 x spread.")
      .field("trajectory_centroid_k", &FilterOptions::trajectory_centroid_k, "[1, 10000].")
      .field("clearance_filter", &FilterOptions::clearance_filter, "On/off.")
      .field("swept_radius", &FilterOptions::swept_radius,
             "Radius of the body that drove (map units); None: auto.")
      .done();
  Options<VerticalOptions>(m, "VerticalOptions", "Up, floor and ceiling (structure/vertical.h).")
      .field("up", &VerticalOptions::up, "Unit up vector; None: estimated.")
      .field("floor_height", &VerticalOptions::floor_height, "Along up; None: estimated.")
      .field("ceiling_height", &VerticalOptions::ceiling_height, "Along up; None: estimated.")
      .field("held_floor_height", &VerticalOptions::held_floor_height,
             "A floor plane of an earlier estimate, kept while the fit stays within two plane "
             "tolerances of it (IncrementalBuilder holds its last build's); None: fit.")
      .field("held_ceiling_height", &VerticalOptions::held_ceiling_height,
             "As held_floor_height, for the ceiling.")
      .field("plane_tolerance", &VerticalOptions::plane_tolerance, "None: auto.")
      .field("height_cap", &VerticalOptions::height_cap, "None: auto.")
      .field("max_plane_tilt_deg", &VerticalOptions::max_plane_tilt_deg, "Degrees.")
      .field("min_plane_support", &VerticalOptions::min_plane_support, "Share of points.")
      .field("local_heights", &VerticalOptions::local_heights, "Per-tile floor and ceiling.")
      .field("tile_size", &VerticalOptions::tile_size, "None: auto.")
      .field("min_tile_support", &VerticalOptions::min_tile_support, "Points per tile.")
      .done();
  Options<ObservedFreeOptions>(m, "ObservedFreeOptions",
                               "Space seen free (carving/observed_free.h).")
      .field("cell_size", &ObservedFreeOptions::cell_size, "None: auto.")
      .field("relative_depth_noise", &ObservedFreeOptions::relative_depth_noise, "Share of depth.")
      .field("noise_sigmas", &ObservedFreeOptions::noise_sigmas, "Sigmas the ray stops short.")
      .field("min_ray_stop", &ObservedFreeOptions::min_ray_stop, "None: auto.")
      .field("swept_radius", &ObservedFreeOptions::swept_radius,
             "Set from filters.swept_radius by the build.")
      .field("field_of_view_deg", &ObservedFreeOptions::field_of_view_deg, "Inferred viewers' FOV.")
      .field("max_inferred_viewers", &ObservedFreeOptions::max_inferred_viewers, "Per point.")
      .field("viewer_spacing", &ObservedFreeOptions::viewer_spacing, "None: auto.")
      .field("max_range", &ObservedFreeOptions::max_range, "None: auto.")
      .field("max_blocked_share", &ObservedFreeOptions::max_blocked_share, "Share.")
      .field("min_points_per_column", &ObservedFreeOptions::min_points_per_column, "Points.")
      .field("num_threads", &ObservedFreeOptions::num_threads, "Set by the build.")
      .done();
  Options<MvieOptions>(m, "MvieOptions", "The inscribed-ellipsoid solver (geometry/mvie.h).")
      .field("gap_tolerance", &MvieOptions::gap_tolerance, "On log det.")
      .field("max_newton_iterations", &MvieOptions::max_newton_iterations, "Newton steps.")
      .done();
  Options<InflationOptions>(m, "InflationOptions", "Growing one region (inflation/iris.h).")
      .field("max_iterations", &InflationOptions::max_iterations, "IRIS rounds, [1, 100].")
      .field("volume_growth_tolerance", &InflationOptions::volume_growth_tolerance, "[0, 10].")
      .field("margin", &InflationOptions::margin, "Distance every kept point keeps outside.")
      .field("keep_seed_segment", &InflationOptions::keep_seed_segment, "Keep the next seed in.")
      .field("seed_clearance_fraction", &InflationOptions::seed_clearance_fraction, "(0, 0.1].")
      .field("certificate_tolerance", &InflationOptions::certificate_tolerance, ">= 0.")
      .field("round_gap_tolerance", &InflationOptions::round_gap_tolerance,
             "Ellipsoid gap inside the rounds, [mvie.gap_tolerance, 1].")
      .field("mvie", &InflationOptions::mvie, "MvieOptions.")
      .done();
  Options<BuildOptions>(m, "BuildOptions",
                        "Every option of a build (pipeline/options.h); None lengths are auto.")
      .field("filters", &BuildOptions::filters, "FilterOptions.")
      .property(
          "unknown", [](const BuildOptions& o) { return std::string(ToString(o.unknown)); },
          [](BuildOptions& o, const std::string& v) { o.unknown = ParseUnknownPolicy(v); },
          "'occupied' (default: regions stay in space seen free) or 'free' (the paper's).")
      .property(
          "body_frame", [](const BuildOptions& o) { return std::string(ToString(o.body_frame)); },
          [](BuildOptions& o, const std::string& v) { o.body_frame = ParseBodyFrame(v); },
          "'auto', 'camera' or 'robot': the frame the orientations are written in.")
      .field("vertical", &BuildOptions::vertical, "VerticalOptions.")
      .field("observed_free", &BuildOptions::observed_free, "ObservedFreeOptions.")
      .field("seed_spacing", &BuildOptions::seed_spacing, "Arc length between seeds; None: auto.")
      .field("box_half_extent", &BuildOptions::box_half_extent, "Region box; None: auto.")
      .field("k_nearest", &BuildOptions::k_nearest, "Points each inflation works with.")
      .field("max_seeds", &BuildOptions::max_seeds, "Upper bound on seeds.")
      .field("inflation", &BuildOptions::inflation, "InflationOptions.")
      .field("num_threads", &BuildOptions::num_threads, "0: every core the process may use.")
      .done();
}

}  // namespace

// ---- Values: points, trajectories --------------------------------------------------------------

namespace {

Trajectory MakeTrajectory(py::handle positions, py::handle quaternions, py::handle timestamps) {
  Trajectory t = PosesOfPositions(positions, "positions");
  const size_t n = t.size();
  if (!quaternions.is_none()) {
    const DoubleArray q = AsDoubles(quaternions, "quaternions");
    if (q.ndim() != 2 || q.shape(1) != 4 || static_cast<size_t>(q.shape(0)) != n) {
      throw InputError("quaternions: expected an (N, 4) array (x, y, z, w) with N = " +
                       std::to_string(n) + ", got shape " + ShapeOf(q));
    }
    for (size_t i = 0; i < n; ++i) {
      const double* r = q.data() + 4 * i;
      Eigen::Quaterniond qi(r[3], r[0], r[1], r[2]);
      const double norm = qi.norm();
      if (!std::isfinite(norm) || std::abs(norm - 1.0) > kQuaternionNormTolerance) {
        throw InputError("quaternions: row " + std::to_string(i) + " has norm " +
                         std::to_string(norm) + ", not a unit quaternion");
      }
      t[i].orientation = qi.normalized();
      t[i].has_orientation = true;
    }
  }
  if (!timestamps.is_none()) {
    const DoubleArray s = AsDoubles(timestamps, "timestamps");
    if (s.ndim() != 1 || static_cast<size_t>(s.shape(0)) != n) {
      throw InputError("timestamps: expected an (N,) array with N = " + std::to_string(n) +
                       ", got shape " + ShapeOf(s));
    }
    for (size_t i = 0; i < n; ++i) t[i].timestamp = s.data()[i];
  }
  return t;
}

void BindValues(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "Poses in driving order: T_map_body, body frame x right, y down, z "
                         "forward as the readers give it (core/types.h).")
      .def(py::init(&MakeTrajectory), py::arg("positions"), py::arg("quaternions") = py::none(),
           py::arg("timestamps") = py::none(),
           "positions (N, 3); quaternions (N, 4) as x, y, z, w (TUM's order), or None for "
           "positions only; timestamps (N,) seconds, or None.")
      .def("__len__", [](const Trajectory& t) { return t.size(); })
      .def_property_readonly(
          "positions",
          [](const Trajectory& t) {
            Points p(t.size());
            for (size_t i = 0; i < t.size(); ++i) p[i] = t[i].position;
            return FromPoints(p);
          },
          "(N, 3) body origins.")
      .def_property_readonly(
          "quaternions",
          [](const Trajectory& t) {
            py::array_t<double> a({static_cast<py::ssize_t>(t.size()), py::ssize_t{4}});
            double* o = a.mutable_data();
            for (size_t i = 0; i < t.size(); ++i) {
              const Eigen::Quaterniond& q = t[i].orientation;
              o[4 * i] = q.x(), o[4 * i + 1] = q.y(), o[4 * i + 2] = q.z(), o[4 * i + 3] = q.w();
            }
            return a;
          },
          "(N, 4) orientations as x, y, z, w (identity where the input had none).")
      .def_property_readonly(
          "timestamps",
          [](const Trajectory& t) {
            py::array_t<double> a(static_cast<py::ssize_t>(t.size()));
            for (size_t i = 0; i < t.size(); ++i) a.mutable_data()[i] = t[i].timestamp;
            return a;
          },
          "(N,) seconds; NaN where the input has none.")
      .def_property_readonly(
          "has_orientation",
          [](const Trajectory& t) {
            py::array_t<bool> a(static_cast<py::ssize_t>(t.size()));
            for (size_t i = 0; i < t.size(); ++i) a.mutable_data()[i] = t[i].has_orientation;
            return a;
          },
          "(N,) False where the input gave positions only.")
      .def("__repr__", [](const Trajectory& t) {
        return "<navspace.Trajectory of " + std::to_string(t.size()) + " poses>";
      });

  py::class_<MapPoints>(m, "MapPoints",
                        "Map points and which pose saw which point, where the input says so.")
      .def(py::init([](py::handle points, py::handle observations) {
             MapPoints mp;
             mp.points = ToPoints(points, "points");
             mp.observations = ToObservations(observations);
             return mp;
           }),
           py::arg("points"), py::arg("observations") = py::none(),
           "points (N, 3); observations (M, 2) rows (pose index, point index), or None.")
      .def("__len__", [](const MapPoints& p) { return p.points.size(); })
      .def_property_readonly(
          "points", [](const MapPoints& p) { return FromPoints(p.points); }, "(N, 3) float64.")
      .def_property_readonly(
          "observations",
          [](const MapPoints& p) {
            py::array_t<std::int32_t> a(
                {static_cast<py::ssize_t>(p.observations.size()), py::ssize_t{2}});
            for (size_t i = 0; i < p.observations.size(); ++i) {
              a.mutable_data()[2 * i] = p.observations[i].pose;
              a.mutable_data()[2 * i + 1] = p.observations[i].point;
            }
            return a;
          },
          "(M, 2) int32 rows (pose, point); empty where the input has none.")
      .def_readonly("dropped_nan", &MapPoints::dropped_nan,
                    "Points the reader dropped for a NaN coordinate (PCD).")
      .def(
          "__array__",
          [](const MapPoints& p, py::object dtype) {
            py::array a = FromPoints(p.points);
            return dtype.is_none() ? a : a.attr("astype")(dtype).cast<py::array>();
          },
          py::arg("dtype") = py::none())
      .def("__repr__", [](const MapPoints& p) {
        return "<navspace.MapPoints of " + std::to_string(p.points.size()) + " points, " +
               std::to_string(p.observations.size()) + " observations>";
      });

  m.def(
      "read_points",
      [](py::handle path, const std::string& format) {
        const std::string p = ToPath(path);
        const PointFormat f = ParsePointFormat(format);
        py::gil_scoped_release release;
        return ReadMapPoints(p, f);
      },
      py::arg("path"), py::arg("format") = "auto",
      "Map points of a file: PLY, PCD, xyz, ORB-SLAM, BAL or COLMAP; 'auto' by extension or "
      "content (io/map_reader.h).");
  m.def(
      "read_trajectory",
      [](py::handle path, const std::string& format) {
        const std::string p = ToPath(path);
        const TrajectoryFormat f = ParseTrajectoryFormat(format);
        py::gil_scoped_release release;
        return ReadTrajectory(p, f);
      },
      py::arg("path"), py::arg("format") = "auto",
      "Poses of a file: TUM, KITTI, xyz, COLMAP or BAL; 'auto' by content "
      "(io/trajectory_reader.h).");
  m.def(
      "read_map_with_poses",
      [](py::handle path, const std::string& format) {
        const std::string p = ToPath(path);
        const PointFormat f = ParsePointFormat(format);
        MapWithPoses both;
        {
          py::gil_scoped_release release;
          both = ReadMapWithPoses(p, f);
        }
        return py::make_tuple(std::move(both.map), std::move(both.trajectory));
      },
      py::arg("path"), py::arg("format") = "auto",
      "(points, poses) of a file that holds both (a BAL problem), read once: what read_points "
      "and read_trajectory give, in half the time (io/map_reader.h).");
}

}  // namespace

// ---- Maps --------------------------------------------------------------------------------------

namespace {

Map MapOf(FreeSpaceMap map) {
  Map m;
  m.map = std::move(map);
  return m;
}

py::object Json(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

void BindMaps(py::module_& m) {
  py::class_<Ellipsoid>(m, "Ellipsoid", "{C u + d : |u| <= 1}.")
      .def_readonly("C", &Ellipsoid::C, "(3, 3) symmetric positive definite.")
      .def_readonly("d", &Ellipsoid::d, "(3,) centre.")
      .def_property_readonly("volume", &Ellipsoid::Volume);

  py::class_<Certificate>(m, "Certificate", "A region checked against every kept point.")
      .def_readonly("points_checked", &Certificate::points_checked)
      .def_readonly("segments_checked", &Certificate::segments_checked)
      .def_readonly("violations", &Certificate::violations)
      .def_readonly("min_point_clearance", &Certificate::min_point_clearance)
      .def_property_readonly("certified", &Certificate::certified);

  py::class_<Region>(m, "Region", "One convex region {x | A x <= b} grown from one seed.")
      .def_readonly("id", &Region::id)
      .def_property_readonly("seed", [](const Region& r) { return FromVec3(r.seed); })
      .def_readonly("path_length", &Region::path_length, "Arc length of the seed.")
      .def_property_readonly(
          "A", [](const Region& r) { return FacesOf(r.polytope); }, "(K, 3) unit face normals.")
      .def_property_readonly(
          "b", [](const Region& r) { return OffsetsOf(r.polytope); }, "(K,) offsets.")
      .def_readonly("ellipsoid", &Region::ellipsoid, "The inscribed ellipsoid.")
      .def_property_readonly(
          "vertices", [](const Region& r) { return FromPoints(r.vertices); }, "(V, 3).")
      .def_property_readonly(
          "triangles",
          [](const Region& r) {
            py::array_t<std::int32_t> a(
                {static_cast<py::ssize_t>(r.triangles.size()), py::ssize_t{3}});
            for (size_t i = 0; i < r.triangles.size(); ++i) {
              for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = r.triangles[i][k];
            }
            return a;
          },
          "(T, 3) vertex indices, outward counter-clockwise.")
      .def_property_readonly("status", [](const Region& r) { return ToString(r.status); })
      .def_readonly("iterations", &Region::iterations)
      .def_readonly("obstacle_points", &Region::obstacle_points)
      .def_readonly("contains_next_seed", &Region::contains_next_seed)
      .def_readonly("certificate", &Region::certificate)
      .def_readonly("time_s", &Region::time_s)
      .def(
          "contains",
          [](const Region& r, py::handle x, double tol) -> py::object {
            const Queries q = ToQueries(x, "x");
            if (q.single) return py::bool_(r.polytope.Contains(q.points[0], tol));
            py::array_t<bool> out(static_cast<py::ssize_t>(q.points.size()));
            for (size_t i = 0; i < q.points.size(); ++i) {
              out.mutable_data()[i] = r.polytope.Contains(q.points[i], tol);
            }
            return std::move(out);
          },
          py::arg("x"), py::arg("tol") = 1e-9, "A x <= b + tol, for a point or an (N, 3) array.")
      .def("__repr__", [](const Region& r) {
        return "<navspace.Region " + std::to_string(r.id) + ": " +
               std::to_string(r.polytope.num_faces()) + " faces, " + ToString(r.status) + ">";
      });

  py::class_<Map>(m, "FreeSpaceMap",
                  "Certified regions, their adjacency and the obstacles they are certified "
                  "against (pipeline/free_space_map.h).")
      .def("__len__", [](const Map& map) { return map.map.regions.size(); })
      .def_property_readonly(
          "regions",
          [](py::object self) {
            const Map& map = self.cast<const Map&>();
            py::list list;
            for (const Region& r : map.map.regions) {
              list.append(py::cast(&r, py::return_value_policy::reference_internal, self));
            }
            return list;
          },
          "The regions (views into this map).")
      .def_property_readonly(
          "adjacency",
          [](const Map& map) {
            const auto& adj = map.map.adjacency;
            py::array_t<std::int32_t> a({static_cast<py::ssize_t>(adj.size()), py::ssize_t{2}});
            for (size_t i = 0; i < adj.size(); ++i) {
              a.mutable_data()[2 * i] = adj[i].first;
              a.mutable_data()[2 * i + 1] = adj[i].second;
            }
            return a;
          },
          "(E, 2) pairs i < j of overlapping regions.")
      .def_property_readonly(
          "obstacles", [](const Map& map) { return FromPoints(map.map.obstacles); },
          "(N, 3) the kept points every region is certified against.")
      .def_property_readonly(
          "frontier_walls",
          [](const Map& map) {
            const Segments& s = map.map.frontier_walls;
            py::array_t<double> a(
                {static_cast<py::ssize_t>(s.size()), py::ssize_t{2}, py::ssize_t{3}});
            for (size_t i = 0; i < s.size(); ++i) {
              std::memcpy(a.mutable_data() + 6 * i, s[i].a.data(), sizeof(Vec3));
              std::memcpy(a.mutable_data() + 6 * i + 3, s[i].b.data(), sizeof(Vec3));
            }
            return a;
          },
          "(W, 2, 3) frontier walls of unknown space (occupied policy).")
      .def_property_readonly(
          "trajectory", [](const Map& map) { return map.map.trajectory; },
          "The driven trajectory (camera convention).")
      .def_property_readonly("margin", [](const Map& map) { return map.map.margin; })
      .def_property_readonly(
          "up", [](const Map& map) { return FromVec3(map.map.up); }, "Unit up in the map frame.")
      .def_property_readonly(
          "report",
          [](const Map& map) -> py::object {
            if (!map.report) return py::none();
            return Json(BuildReportToJson(*map.report, map.options, map.map, map.inputs_json));
          },
          "The build's report.json as a dict (None for a loaded map).")
      .def_property_readonly(
          "summary",
          [](const Map& map) -> py::object {
            if (!map.report) return py::none();
            return py::str(BuildSummary(*map.report));
          },
          "What `navspace build` prints (None for a loaded map).")
      .def(
          "to_json", [](const Map& map) { return RegionsToJson(map.map); },
          "regions.json text (navspace.regions/1).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            return MapOf(RegionsFromJson(text, source));
          },
          py::arg("text"), py::arg("source") = "<string>",
          "A map from regions.json text; every region is checked.")
      .def("__repr__", [](const Map& map) {
        return "<navspace.FreeSpaceMap of " + std::to_string(map.map.regions.size()) +
               " regions, " + std::to_string(map.map.obstacles.size()) + " kept points>";
      });

  m.def(
      "_build_free_space",
      [](py::handle points, py::handle trajectory, const BuildOptions& options) {
        MapPoints input;
        if (py::isinstance<MapPoints>(points)) {
          input = points.cast<const MapPoints&>();
        } else {
          input.points = ToPoints(points, "points");
        }
        const Trajectory traj = ToTrajectory(trajectory, "trajectory");
        Map result;
        result.options = options;
        py::gil_scoped_release release;
        BuildReport report;
        result.map = BuildFreeSpace(input, traj, options, &report);
        result.report = std::move(report);
        return result;
      },
      py::arg("points"), py::arg("trajectory"), py::arg("options"));

  m.def(
      "save_map",
      [](const Map& map, py::handle dir) {
        const std::string d = ToPath(dir);
        py::gil_scoped_release release;
        return SaveMap(map.map, d);
      },
      py::arg("map"), py::arg("dir"),
      "Writes regions.json, obstacles.ply and hulls.ply into dir (created where missing); "
      "returns the names written.");
  m.def(
      "load_map",
      [](py::handle dir) {
        const std::string d = ToPath(dir);
        py::gil_scoped_release release;
        return MapOf(LoadMap(d));
      },
      py::arg("dir"), "Reads a map folder (navspace build's --out, or save_map's).");
}

// ---- Worlds and evaluation ---------------------------------------------------------------------

void BindWorlds(py::module_& m) {
  py::class_<GroundTruth>(m, "GroundTruth", "Exact free space of a built-in world.")
      .def_readonly("name", &GroundTruth::name)
      .def_readonly("floor_z", &GroundTruth::floor_z)
      .def_readonly("ceiling_z", &GroundTruth::ceiling_z)
      .def_property_readonly("free_volume", &GroundTruth::FreeVolume)
      .def_property_readonly(
          "bounds",
          [](const GroundTruth& t) {
            return FromPoints({t.bounds.min(), t.bounds.max()});
          },
          "(2, 3) lower and upper corner of the free space (world frame).")
      .def(
          "is_free",
          [](const GroundTruth& t, py::handle x) -> py::object {
            const Queries q = ToQueries(x, "x");
            const Eigen::Isometry3d world_from_map = t.map_from_world.inverse();
            if (q.single) return py::bool_(t.IsFree(world_from_map * q.points[0]));
            py::array_t<bool> out(static_cast<py::ssize_t>(q.points.size()));
            for (size_t i = 0; i < q.points.size(); ++i) {
              out.mutable_data()[i] = t.IsFree(world_from_map * q.points[i]);
            }
            return std::move(out);
          },
          py::arg("x"), "Map-frame points in the true free space.")
      .def(
          "signed_distance",
          [](const GroundTruth& t, py::handle x) -> py::object {
            const Queries q = ToQueries(x, "x");
            const Eigen::Isometry3d world_from_map = t.map_from_world.inverse();
            if (q.single) return py::float_(t.SignedDistance(world_from_map * q.points[0]));
            py::array_t<double> out(static_cast<py::ssize_t>(q.points.size()));
            for (size_t i = 0; i < q.points.size(); ++i) {
              out.mutable_data()[i] = t.SignedDistance(world_from_map * q.points[i]);
            }
            return std::move(out);
          },
          py::arg("x"), "Distance to the true walls, positive inside (map-frame points).")
      .def("to_json", &GroundTruthToJson, "truth.json text (navspace.truth/1).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            return GroundTruthFromJson(text, source);
          },
          py::arg("text"), py::arg("source") = "<string>");

  py::class_<SyntheticWorld>(m, "World",
                             "A built-in synthetic world: noisy map points, drifted trajectory, "
                             "exact truth (world/synthetic_world.h).")
      .def_property_readonly("name", [](const SyntheticWorld& w) { return w.truth.name; })
      .def_readonly("points", &SyntheticWorld::map, "MapPoints with observations.")
      .def_readonly("trajectory", &SyntheticWorld::trajectory, "The drifted estimate.")
      .def_readonly("true_trajectory", &SyntheticWorld::true_trajectory)
      .def_readonly("truth", &SyntheticWorld::truth)
      .def_property_readonly("true_points",
                             [](const SyntheticWorld& w) { return FromPoints(w.true_points); })
      .def_property_readonly(
          "point_kind",
          [](const SyntheticWorld& w) {
            py::array_t<std::int32_t> a(static_cast<py::ssize_t>(w.point_kind.size()));
            for (size_t i = 0; i < w.point_kind.size(); ++i) {
              a.mutable_data()[i] = static_cast<int>(w.point_kind[i]);
            }
            return a;
          },
          "(N,) 0 surface, 1 far outlier, 2 misleading (inside the free space).");

  m.def("world_names", &BuiltInWorldNames, "The built-in worlds' names.");
  m.def(
      "make_world",
      [](const std::string& name, std::uint64_t seed) {
        py::gil_scoped_release release;
        return MakeBuiltInWorld(name, seed);
      },
      py::arg("name") = "square_loop", py::arg("seed") = 1, "A built-in world.");
  m.def(
      "_evaluate",
      [](const Map& map, const GroundTruth& truth, const EvaluationOptions& options) {
        std::string json;
        {
          py::gil_scoped_release release;
          json = ToJson(Evaluate(map.map, truth, options));
        }
        return Json(json);
      },
      py::arg("map"), py::arg("truth"), py::arg("options"));
  Options<EvaluationOptions>(m, "EvaluationOptions", "Metrics against ground truth.")
      .field("cell_length", &EvaluationOptions::cell_length, "Boundary cells along walls.")
      .field("samples", &EvaluationOptions::samples, "Monte Carlo samples, 1000 to 1e7.")
      .field("seed", &EvaluationOptions::seed, "Sampler seed.")
      .field("deep_unsafe_depth", &EvaluationOptions::deep_unsafe_depth, ">= 0.")
      .done();
}

}  // namespace

}  // namespace navspace::python

PYBIND11_MODULE(_navspace, m) {
  using namespace navspace::python;
  m.doc() = "navspace: navigable free space from sparse, noisy SLAM map points.";
  PyObject* value_error = PyExc_ValueError;
  g_input_error = NewException(m, "InputError", value_error,
                               "Bad input data; file, line and reason as attributes.");
  py::tuple file_bases = py::make_tuple(py::handle(g_input_error), py::handle(PyExc_OSError));
  g_input_file_error = NewException(m, "InputFileError", file_bases.ptr(),
                                    "An input file that cannot be opened or read.");
  g_option_error =
      NewException(m, "OptionError", value_error, "An option out of range; field as attribute.");
  g_output_error =
      NewException(m, "OutputError", PyExc_OSError, "A result that cannot be written.");
  py::register_exception_translator(&TranslateErrors);
  BindOptions(m);
  BindValues(m);
  BindMaps(m);
  BindWorlds(m);
  BindPlanning(m);
}
