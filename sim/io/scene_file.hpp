// Scene files (JSON, assets/scenes/): read into a Scene with its mechanism
// file, torque history and render and ODE sections. Every problem is an
// InputError naming the file and the field.
#pragma once

#include <string>

#include "sim/model/scene.hpp"

namespace loopsim {

Scene load_scene(const std::string& path);

}  // namespace loopsim
