#pragma once
// Conversions between NumPy arrays and navspace's value types, shared by the module's
// translation units. Every conversion error is an InputError (ValueError in Python) that names
// the argument and the shape it got.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "navspace/core/types.h"
#include "navspace/geometry/polytope.h"

// A Trajectory is a class in Python (navspace.Trajectory, with array properties), not a list of
// poses: every translation unit sees it opaque.
PYBIND11_MAKE_OPAQUE(navspace::Trajectory)

namespace navspace::python {

namespace py = pybind11;

/// A C-contiguous double array, converted from any array-like (lists, float32, int).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An (N, 3) array-like as points. @throws InputError naming `what` for another shape.
Points ToPoints(py::handle object, const char* what);
/// A (3,) array-like as one point.
Vec3 ToVec3(py::handle object, const char* what);
/// Points as a new (N, 3) float64 array.
py::array_t<double> FromPoints(const Points& points);
py::array_t<double> FromVec3(const Vec3& v);

/// A polytope's A (K, 3) and b (K,) as new arrays.
py::array_t<double> FacesOf(const Polytope& P);
py::array_t<double> OffsetsOf(const Polytope& P);

/// Positions (N, 3) as poses without orientation.
Trajectory PosesOfPositions(py::handle positions, const char* what);
/// A navspace.Trajectory as it is, or positions (N, 3) as poses without orientation.
Trajectory ToTrajectory(py::handle object, const char* what);
/// An (M, 2) integer array-like of rows (pose, point); None gives none.
std::vector<Observation> ToObservations(py::handle object);

/// A query argument: one point (3,) or many (N, 3). `single` says which, so that a function
/// answers a scalar for a point and an array for an array.
struct Queries {
  Points points;
  bool single = false;
};
Queries ToQueries(py::handle object, const char* what);

/// str or os.PathLike as a path string (os.fspath); TypeError otherwise.
std::string ToPath(py::handle object);

}  // namespace navspace::python
