// ViewState: what the user of `relief view` controls (docs/view_api.md, STATE), as plain data; its
// JSON form, the merge of a client's partial update into it (validated whole before anything
// changes, one-line errors), and the `relief render` options and command line that reproduce the
// image of a state, so that anything seen in the browser can be rendered again from a shell.
#pragma once

#include <string>

#include "relief/math/vec.h"
#include "relief/render/renderer.h"
#include "relief/tools/render_job.h"

namespace relief {

struct ViewState {
  // The camera, as --look-from / --look-at / --up / --fov (degrees) say it.
  Vec3f look_from{0, 0, 1}, look_at{0, 0, 0}, up{0, 1, 0};
  float fov = 45;
  std::string normal_maps = "on";               // on | off
  std::string normal_map_convention = "file";   // file | opengl | directx
  std::string shading_normals = "matte";        // matte | schussler | flip | chiang | estevez
  int spp = 64;                                 // the progressive render stops here
  std::string env = "scene";                    // scene | sky | white | "r,g,b" (never a file)
  bool preview = false;                         // reduced resolution while the user drags
  // Display only: changing these re-encodes the frame, the accumulation goes on.
  std::string aov = "beauty";                   // beauty | an AOV name (film/film.h)
  float exposure = 0;                           // stops
  std::string tonemap = "clamp";                // clamp | aces | reinhard
};

// The state a session starts in: the camera `options` pick for the prepared scene (job_camera, with
// its look-at point at the scene's centre when the options give none), the options' spp, normal
// maps, convention, shading-normal mode, exposure and tone map; env "scene".
ViewState initial_view_state(const RenderOptions& options, const Scene& scene, const Camera& camera);

// STATE as JSON (floats with %.9g).
std::string view_state_json(const ViewState& state);

// Merges a JSON object holding any subset of STATE's fields into `state`. Every field is checked
// (type, range, names; look_from and look_at must differ) before any is applied, so a bad update
// changes nothing. Throws relief::Error("state: ...") with one line: not JSON, nesting deeper than a
// state has, not an object, an unknown field, or a bad value (naming the field and the value).
void merge_view_state(ViewState& state, const std::string& json_text);

// Whether going from `a` to `b` needs a new accumulation (anything but the display fields changed).
bool view_restarts(const ViewState& a, const ViewState& b);

// The render options of `base` (the command line `relief view` was started with) with the state's
// camera, spp, normal maps, convention, shading normals, environment (env "scene" keeps base's
// --env, "white" is 1,1,1), AOV (none for beauty) and display transform.
RenderOptions view_render_options(const RenderOptions& base, const ViewState& state);

// The `relief render` command line that renders the state's image (with `-o view.png` last; for an
// AOV, `--aov NAME` and the image is view.NAME.png): every option of `base` that differs from its
// default and decides the image, then the state's. Arguments are shell-quoted where needed.
std::string view_render_command(const RenderOptions& base, const ViewState& state);

// The AOVs a session accumulates (all of them), in film/film.h's order.
const std::vector<Aov>& view_aovs();

// "x,y,z" with each component printed %.9g (parse_vec3 reads it back to the same floats).
std::string vec3_text(Vec3f v);

}  // namespace relief
