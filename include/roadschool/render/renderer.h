#pragma once
// The renderer: OSMesa (llvmpipe, OpenGL 3.3 core, no GPU, no display) draws
// the BEV and the cameras of one episode. The static scene (roads,
// markings, sidewalks, lights, buildings) is built and uploaded once, at
// construction; each frame only the actors and the light states move.
// Figures and facts: docs/rendering.md.

#include <memory>
#include <string>
#include <vector>

#include "roadschool/render/bev.h"
#include "roadschool/render/camera.h"
#include "roadschool/render/conditions.h"
#include "roadschool/render/image.h"
#include "roadschool/sim/world.h"

namespace roadschool::render {

struct RenderConfig {
  BevConfig bev;
  std::vector<CameraConfig> cameras = {CameraConfig{}};  // the rig; the first is the front camera
  std::string condition;  // visual condition; empty: the route's (RouteSpec.condition)
  /// LP_NUM_THREADS (llvmpipe's rasteriser threads) to set if the environment
  /// does not: 0 renders in the calling thread, the fastest on one core. It
  /// only takes effect before the first renderer of the process; < 0 leaves it.
  int lp_threads = 0;
  /// Times each pass (with a glFinish after it, which costs a little): profile().
  bool profile = false;
};

/// Where the time goes, cumulative over frames (RenderConfig::profile).
struct RenderProfile {
  int64_t bev_frames = 0, camera_frames = 0;
  double bev_s = 0;               // [s] BEV, all of it
  double camera_prepare_s = 0;    // [s] culling, instances, uniforms (CPU)
  double camera_surfaces_s = 0;   // [s] roads, ground, details, vehicles, lamps
  double camera_facades_s = 0;    // [s] buildings with windows
  double camera_sky_s = 0;        // [s] sky and rain
  double camera_read_s = 0;       // [s] glReadPixels
  int64_t camera_triangles = 0;   // static triangles submitted (after culling), summed
  int64_t camera_instances = 0;   // vehicles, pedestrians and lamps drawn, summed
  int64_t camera_draws = 0;       // static draw ranges submitted, summed
  int64_t camera_rasterised = 0;  // triangles left after clipping and culling (all passes), summed
};

class Renderer {
 public:
  /// Creates an offscreen OpenGL context and uploads the static scene of the
  /// model's map and route. Throws InputError for an unknown condition.
  explicit Renderer(const sim::WorldModel& model, const RenderConfig& config = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Switches the visual condition (InputError for an unknown name).
  void SetCondition(const std::string& name);
  const Condition& condition() const;
  const RenderConfig& config() const;

  /// The BEV of the state: C x H x W, channels as BevChannel.
  void RenderBev(const sim::WorldState& state, BevImage* out);
  /// Camera `index` of the rig (0: the first) seeing the state.
  void RenderCamera(const sim::WorldState& state, size_t index, Image* out);
  /// Every camera of the rig; `out` is resized to the rig.
  void RenderCameras(const sim::WorldState& state, std::vector<Image>* out);

  /// Counts of the static scene, for tests and docs.
  struct SceneStats {
    size_t bev_triangles = 0, camera_triangles = 0, buildings = 0, light_heads = 0, light_bars = 0;
  };
  SceneStats stats() const;
  const RenderProfile& profile() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roadschool::render
