// Reading back what navspace build wrote: the map, and the raw points it came from.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <optional>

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

std::optional<Points> RawInputPoints(const std::string& dir, std::string* source) {
  std::string why = "report.json names no raw input";
  std::ifstream in(std::filesystem::path(dir) / "report.json");
  if (!in) {
    why = "the map folder has no report.json";
  } else {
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
        path = path.lexically_normal();
        if (!std::filesystem::exists(path)) {
          why = "the raw input " + path.string() + " named in report.json was not found";
        } else {
          try {
            Points raw = ReadMapPoints(path.string(),
                                       ParsePointFormat(inputs.value("points_format", "auto")))
                             .points;
            *source = "raw points of " + path.string();
            return raw;
          } catch (const std::exception& e) {
            why = "the raw input named in report.json could not be read: " + std::string(e.what());
          }
        }
      }
    } catch (const nlohmann::json::exception& e) {
      why = "report.json is malformed: " + std::string(e.what());
    }
  }
  *source = "kept points (" + why + ")";
  return std::nullopt;
}

Points RawPointsOf(const std::string& dir, const Points& kept, std::string* source) {
  std::optional<Points> raw = RawInputPoints(dir, source);
  return raw ? std::move(*raw) : kept;
}

}  // namespace navspace::cli
