#pragma once
// The static scene of a map, built on the CPU once per model: BEV layers
// (2D triangles) and the camera mesh (lit 3D triangles), both binned into
// square cells so that a frame draws only the cells it can see; plus the
// traffic-light bars and heads whose colours change per frame. Private to
// src/render (no GL here: tests can check it directly).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "roadschool/map/lane_path.h"
#include "roadschool/map/network.h"
#include "roadschool/render/bev.h"

namespace roadschool::render {

struct V2 {
  float x, y;
};

/// One vertex of the camera mesh: position [m], normal (snorm8), colour and material.
struct MeshVertex {
  float x, y, z;
  int8_t nx, ny, nz, pad;
  uint8_t r, g, b, material;
};
static_assert(sizeof(MeshVertex) == 20);

/// How the camera shader treats a surface (the vertex colour's fourth byte).
enum Material : uint8_t {
  kMatPaint = 0,  // colour times the instance tint (car bodies, clothes)
  kMatPlain,      // diffuse, untinted (poles, tyres, skin)
  kMatEmissive,   // lamps: glow (the instance tint is their colour)
  kMatAsphalt,    // road surface: grain, wet reflections
  kMatMarking,    // road paint: wet reflections
  kMatConcrete,   // sidewalks and kerbs
  kMatBuilding,   // facades with windows (some lit at night)
  kMatGround,     // the verge: grass (painted by the background pass)
  kMatShadow,     // a translucent dark blob under a vehicle
  kMatGlass,      // car windows: reflect the sky
  kMatRoof,       // building roofs
  kMatTailLight,  // red at the back of cars, glowing at night
  kMatHeadLight,  // at the front of cars, glowing at night
};

/// The BEV layers in the order they are drawn, each into one channel with one value.
enum BevLayer : int {
  kLayerJunction = 0,  // junction shapes -> road
  kLayerWalkErase,     // walking areas -> road := 0 (junction corners are not drivable)
  kLayerCarLane,       // car lanes, normal and internal -> road
  kLayerSidewalk,
  kLayerCrossing,
  kLayerLaneSolid,
  kLayerLaneDashed,
  kLayerStopLine,
  kLayerRoute,
  kBevLayerCount
};
struct BevLayerInfo {
  int channel;
  uint8_t value;
};
extern const std::array<BevLayerInfo, kBevLayerCount> kBevLayers;

struct Range {
  int first = 0, count = 0;
};

/// A traffic-light link: index into StaticScene::tl_ids and the light's link index.
struct LightLink {
  int tl = -1;
  int link = -1;
};

/// A BEV light bar: a rectangle at the end of a from-lane, one per controlled connection.
struct LightBar {
  float x, y, yaw;      // centre relative to the scene origin [m], heading of the lane [rad]
  float along, across;  // [m] size along and across the lane
  LightLink link;
};

/// A signal head over a lane on the far side of the junction, facing the
/// lane's drivers; it shows the lane's most permissive link.
struct LightHead {
  float x, y, z;  // centre [m] relative to the origin
  float facing;   // [rad] direction its lamps face
  std::vector<LightLink> links;
};

struct StaticScene {
  Vec2 origin;  // map point that vertex (0, 0) stands for (floats stay precise)
  double cell_m = 32.0;
  int nx = 0, ny = 0;  // cells
  // BEV: triangles grouped by layer, then by cell
  std::vector<V2> bev_vertices;
  std::vector<Range> bev_ranges;  // [layer * nx * ny + cell]
  double bev_margin_m = 0.0;      // farthest a triangle reaches from its cell
  // camera: one vertex buffer, three groups of triangles binned by cell:
  // surfaces (roads, sidewalks, roofs), details (markings, kerbs, signals:
  // drawn only near the camera) and facades (their own shader). The ground
  // and the sky are no mesh: the renderer paints them where nothing else is.
  std::vector<MeshVertex> mesh;
  std::vector<Range> main_ranges, detail_ranges, facade_ranges;  // [cell]
  double mesh_margin_m = 0.0;
  // traffic lights
  std::vector<std::string> tl_ids;
  std::vector<LightBar> bars;
  std::vector<LightHead> heads;
  int buildings = 0;

  int bits = 0;  // cells are numbered along a Morton (Z-order) curve of 2^bits x 2^bits:
                 // a compact area of cells is a few contiguous runs of the buffers

  int cell_count() const { return 1 << (2 * bits); }
  int Cell(int cx, int cy) const {
    int code = 0;
    for (int b = 0; b < bits; ++b) code |= (((cx >> b) & 1) << (2 * b)) | (((cy >> b) & 1) << (2 * b + 1));
    return code;
  }
  /// The centre of a cell [m] (relative to the origin).
  Vec2 CellCentre(int code) const {
    int cx = 0, cy = 0;
    for (int b = 0; b < bits; ++b) {
      cx |= ((code >> (2 * b)) & 1) << b;
      cy |= ((code >> (2 * b + 1)) & 1) << b;
    }
    return {(cx + 0.5) * cell_m, (cy + 0.5) * cell_m};
  }
};

/// Builds the static scene; BEV line widths respect the BEV's pixel size.
StaticScene BuildStaticScene(const map::RoadNetwork& net, const map::LanePath& path, const BevConfig& bev);

/// Unit meshes of the moving things (instanced per frame): x along the
/// heading, y left, z up; x and y in [-0.5, 0.5] scaled by the footprint, z
/// scaled by the height.
std::vector<MeshVertex> CarMesh();
std::vector<MeshVertex> BoxMesh(uint8_t material);  // trucks, buses: one box
std::vector<MeshVertex> FarVehicleMesh();           // any vehicle far away: a box
std::vector<MeshVertex> PedestrianMesh();
std::vector<MeshVertex> LampMesh();  // a lamp disc facing +x, 1 m square

}  // namespace roadschool::render
