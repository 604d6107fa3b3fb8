// Reading back what navspace build wrote: the map, and the raw points it came from.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "cli/commands.h"
#include "navspace/io/map_reader.h"
#include "navspace/world/synthetic_world.h"

namespace navspace::cli {

std::string PathFromFolder(const std::string& file, const std::string& folder) {
  // Symbolic links resolved on both sides, so ".." steps are the file system's, not the text's.
  std::error_code ec;
  const std::filesystem::path f = std::filesystem::weakly_canonical(file, ec);
  if (ec) return file;
  const std::filesystem::path d = std::filesystem::weakly_canonical(folder, ec);
  const std::filesystem::path rel = ec ? std::filesystem::path() : f.lexically_relative(d);
  return rel.empty() ? f.string() : rel.string();
}

Points RawPointsOf(const std::string& dir, const Points& kept, std::string* source) {
  std::ifstream in(std::filesystem::path(dir) / "report.json");
  if (in) {
    try {
      const nlohmann::json inputs = nlohmann::json::parse(in).at("inputs");
      if (inputs.contains("world")) {
        *source = "raw points of the built-in world " + inputs["world"].get<std::string>();
        return MakeBuiltInWorld(inputs["world"].get<std::string>(),
                                inputs.value("world_seed", std::uint64_t{1}))
            .map.points;
      }
      if (inputs.contains("points")) {
        std::filesystem::path path = inputs["points"].get<std::string>();
        if (path.is_relative())
          path = std::filesystem::path(dir) / path;  // relative to the map folder
        if (std::filesystem::exists(path)) {
          *source = "raw points of " + path.lexically_normal().string();
          return ReadMapPoints(path.string(),
                               ParsePointFormat(inputs.value("points_format", "auto")))
              .points;
        }
      }
    } catch (const std::exception&) {
      // fall through to the kept points
    }
  }
  *source = "kept points (the raw input named in report.json was not found)";
  return kept;
}

}  // namespace navspace::cli
