#pragma once
// What the module's translation units share: the map type Python sees, and the binders.

#include <pybind11/pybind11.h>

#include <optional>
#include <string>

#include "navspace/pipeline/free_space_map.h"
#include "navspace/pipeline/report.h"

namespace navspace::python {

/// A FreeSpaceMap as Python holds it: with the report and options of the build that made it
/// (none for a map loaded from a folder).
struct Map {
  FreeSpaceMap map;
  std::optional<BuildReport> report;
  BuildOptions options;
  std::string inputs_json = "{}";
};

void BindPlanning(pybind11::module_& m);

}  // namespace navspace::python
