// The GLSL sources (version 330 core) of SceneDraw's programs
// (scene_draw.hpp): the lit solids, their planar shadows, the ground grid and
// the sky gradient.
#pragma once

namespace loopsim::render::shaders {

extern const char* const kSolidVs;   // every mesh: world position and normal
extern const char* const kSolidFs;   // lit solids, gamma 2 output
extern const char* const kShadowFs;  // flat shadow colour
extern const char* const kGridFs;    // the ground: grid lines fading into the sky
extern const char* const kSkyVs;     // a full-screen triangle at the far plane
extern const char* const kSkyFs;     // the sky's vertical gradient

}  // namespace loopsim::render::shaders
