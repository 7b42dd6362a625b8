// Parsers for the values a user gives relief (vectors, on/off, environment, camera choice),
// shared by the CLI, the render job (tools/render_job.h, which Python also goes through) and tests.
// Each throws relief::Error("--flag: problem") on a bad value. (Numbers: options/numeric_flags.h.)
#pragma once

#include <string>

#include "relief/scene/scene.h"

namespace relief {

// "x,y,z" with three finite numbers.
Vec3f parse_vec3(const std::string& flag, const std::string& text);
// "on" / "off" (also true/false, 1/0).
bool parse_on_off(const std::string& flag, const std::string& text);
// --normal-map-convention opengl|directx: sets every material's normal-map convention (an empty
// text leaves the loaders' choice alone).
void apply_normal_map_convention(Scene& scene, const std::string& text);
// --env: "r,g,b" → constant colour; "sky" → the default sky; FILE.hdr / FILE.exr → equirectangular
// map (loaded here).
Environment parse_environment(const std::string& text);
// --camera NAME|INDEX against the scene's cameras; returns the index.
int find_camera(const Scene& scene, const std::string& text);
// Replaces the scene environment with the default sky if the scene has no light of any kind.
void add_default_light_if_unlit(Scene& scene);

}  // namespace relief
