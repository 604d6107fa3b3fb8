// Registry of the built-in worlds. A new world adds one entry to kWorlds.
#include "navspace/world/synthetic_world.h"

#include <string>

#include "navspace/core/error.h"

namespace navspace {
namespace {

struct BuiltIn {
  const char* name;
  SyntheticWorld (*make)(std::uint64_t seed);
};

SyntheticWorld MakeSquareLoopWithSeed(std::uint64_t seed) {
  SquareLoopOptions options;
  options.seed = seed;
  return MakeSquareLoopWorld(options);
}

SyntheticWorld MakeTwoLoopsWithSeed(std::uint64_t seed) {
  SquareLoopOptions options;
  options.seed = seed;
  return MakeTwoLoopsWorld(options);
}

SyntheticWorld MakeHighHallWithSeed(std::uint64_t seed) {
  SquareLoopOptions options;
  options.seed = seed;
  return MakeHighHallWorld(options);
}

constexpr BuiltIn kWorlds[] = {
    {"square_loop", &MakeSquareLoopWithSeed},
    {"two_loops", &MakeTwoLoopsWithSeed},
    {"high_hall", &MakeHighHallWithSeed},
};

}  // namespace

const char* ToString(PointKind kind) {
  switch (kind) {
    case PointKind::kSurface:
      return "surface";
    case PointKind::kFarOutlier:
      return "far_outlier";
    case PointKind::kMisleading:
      return "misleading";
  }
  return "unknown";
}

std::vector<std::string> BuiltInWorldNames() {
  std::vector<std::string> names;
  for (const BuiltIn& w : kWorlds) names.emplace_back(w.name);
  return names;
}

SyntheticWorld MakeBuiltInWorld(const std::string& name, std::uint64_t seed) {
  for (const BuiltIn& w : kWorlds) {
    if (name == w.name) return w.make(seed);
  }
  std::string known;
  for (const BuiltIn& w : kWorlds) known += (known.empty() ? "" : ", ") + std::string(w.name);
  throw OptionError("world", name, "one of: " + known);
}

}  // namespace navspace
