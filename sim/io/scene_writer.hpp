// Writing a scene back as a scene file (README "Scene files") that load_scene
// reads into the same settings: every number to 17 significant digits, the
// mechanism and a torque history by absolute path. For tuned settings that
// `simulate` and `render` must reproduce exactly (the viewer's "save scene").
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/model/scene.hpp"

namespace loopsim {

nlohmann::json scene_to_json(const Scene& s);
// Throws WriteError when the file cannot be written.
void save_scene(const Scene& s, const std::string& path);

}  // namespace loopsim
