#pragma once
// regions.json read in two steps, so that a reader needing more of the document (LoadMap: the
// obstacles' file and count) parses it once: the second parse of the built-in world's 1.4 MB
// cost navspace plan 16 ms.

#include <nlohmann/json.hpp>

#include <string>

#include "navspace/pipeline/free_space_map.h"

namespace navspace::internal {

/// The document. @throws InputError naming `source` where the text is not JSON.
nlohmann::json ParseRegionsJson(const std::string& text, const std::string& source);

/// The map in the document, checked as RegionsFromJson checks it (that is the two steps).
/// @throws InputError naming `source` and the offending field.
FreeSpaceMap RegionsFromJsonDocument(const nlohmann::json& root, const std::string& source);

}  // namespace navspace::internal
