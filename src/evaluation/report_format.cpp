// EvaluationReport as JSON (nlohmann-json, private to src/) and as a table for people.
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "navspace/evaluation/metrics.h"

namespace navspace {
namespace {

using Json = nlohmann::json;

Json GroupJson(const AreaGroupError& g) {
  return {{"areas", g.areas},
          {"cells", g.cells},
          {"boundary_points", g.boundary_points},
          {"false_points", g.false_points},
          {"outside_points", g.outside_points},
          {"ssd", g.ssd},
          {"mse", g.mse}};
}

void Appendf(std::string* out, const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  *out += buf;
}

}  // namespace

std::string ToJson(const EvaluationReport& r) {
  Json j;
  j["format"] = "navspace.evaluation/1";
  j["world"] = r.world;
  j["options"] = {{"cell_length", r.options.cell_length},
                  {"samples", r.options.samples},
                  {"seed", r.options.seed},
                  {"deep_unsafe_depth", r.options.deep_unsafe_depth}};
  j["regions"] = r.regions;
  j["vertices"] = r.vertices;
  Json areas = Json::array();
  for (const AreaError& a : r.areas) {
    Json cells = Json::array();
    for (const BoundaryCell& c : a.cell_details) {
      cells.push_back({{"t0", c.t0},
                       {"t1", c.t1},
                       {"false_point", c.false_point},
                       {"point", {c.point.x(), c.point.y()}},
                       {"offset", c.offset},
                       {"error", c.error}});
    }
    areas.push_back({{"area", a.area},
                     {"outer", a.outer},
                     {"wall", a.wall},
                     {"cells", a.cells},
                     {"boundary_points", a.boundary_points},
                     {"false_points", a.false_points},
                     {"outside_points", a.outside_points},
                     {"ssd", a.ssd},
                     {"mse", a.mse},
                     {"max_error", a.max_error},
                     {"cell_details", cells}});
  }
  j["boundary"] = {{"areas", areas},
                   {"outer", GroupJson(r.outer)},
                   {"inner", GroupJson(r.inner)},
                   {"all", GroupJson(r.all)}};
  const VolumeMetrics& v = r.volume;
  j["volume"] = {{"free_volume", v.free_volume},
                 {"union_volume", v.union_volume},
                 {"union_volume_stderr", v.union_volume_stderr},
                 {"coverage", v.coverage},
                 {"coverage_stderr", v.coverage_stderr},
                 {"unsafe_share", v.unsafe_share},
                 {"unsafe_share_stderr", v.unsafe_share_stderr},
                 {"deep_unsafe_share", v.deep_unsafe_share},
                 {"deep_unsafe_share_stderr", v.deep_unsafe_share_stderr},
                 {"unsafe_volume", v.unsafe_volume},
                 {"deep_unsafe_volume", v.deep_unsafe_volume},
                 {"coverage_samples_in_free", v.coverage_samples_in_free},
                 {"union_samples", v.union_samples},
                 {"regions_skipped", v.regions_skipped}};
  return j.dump(1) + "\n";
}

std::string ToTable(const EvaluationReport& r) {
  std::string out;
  Appendf(&out, "world %s: %d regions, %d hull vertices; cells %.3g, %d samples, seed %llu\n",
          r.world.c_str(), r.regions, r.vertices, r.options.cell_length, r.options.samples,
          static_cast<unsigned long long>(r.options.seed));
  Appendf(&out, "%-7s %-6s %6s %9s %7s %8s %10s %10s %9s\n", "area", "side", "cells", "boundary",
          "false", "outside", "SSD", "MSE", "max err");
  for (const AreaError& a : r.areas) {
    Appendf(&out, "%-7d %-6s %6d %9d %7d %8d %10.4f %10.5f %9.4f\n", a.area,
            a.outer ? "outer" : "inner", a.cells, a.boundary_points, a.false_points,
            a.outside_points, a.ssd, a.mse, a.max_error);
  }
  auto group = [&](const char* name, const AreaGroupError& g) {
    Appendf(&out, "%-14s %6d %9d %7d %8d %10.4f %10.5f\n", name, g.cells, g.boundary_points,
            g.false_points, g.outside_points, g.ssd, g.mse);
  };
  group("outer total", r.outer);
  group("inner total", r.inner);
  group("all", r.all);
  const VolumeMetrics& v = r.volume;
  Appendf(&out, "free volume %.4f (exact), union of regions %.4f +- %.4f\n", v.free_volume,
          v.union_volume, v.union_volume_stderr);
  Appendf(&out, "coverage %.2f%% +- %.2f%%\n", 100 * v.coverage, 100 * v.coverage_stderr);
  Appendf(&out, "unsafe share %.2f%% +- %.2f%% (volume %.4f)\n", 100 * v.unsafe_share,
          100 * v.unsafe_share_stderr, v.unsafe_volume);
  Appendf(&out, "unsafe deeper than %.3g: %.2f%% +- %.2f%% (volume %.4f)\n",
          r.options.deep_unsafe_depth, 100 * v.deep_unsafe_share, 100 * v.deep_unsafe_share_stderr,
          v.deep_unsafe_volume);
  if (v.regions_skipped > 0) {
    Appendf(&out, "%d regions skipped (empty or unbounded polytope without vertices)\n",
            v.regions_skipped);
  }
  return out;
}

}  // namespace navspace
