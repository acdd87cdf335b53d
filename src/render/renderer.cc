// The OpenGL side of the renderer: shaders, buffers, the BEV and camera passes.

#include "roadschool/render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "gl.h"
#include "roadschool/core/timer.h"
#include "scene.h"
#include "shaders.h"

namespace roadschool::render {

namespace {

GLuint CompileShader(const Gl& gl, GLenum type, const std::string& src) {
  const GLuint s = gl.glCreateShader(type);
  const char* text = src.c_str();
  gl.glShaderSource(s, 1, &text, nullptr);
  gl.glCompileShader(s);
  GLint ok = 0;
  gl.glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    gl.glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("render: shader does not compile: ") + log);
  }
  return s;
}

GLuint LinkProgram(const Gl& gl, const std::string& vs, const std::string& fs) {
  const GLuint p = gl.glCreateProgram();
  const GLuint v = CompileShader(gl, GL_VERTEX_SHADER, vs), f = CompileShader(gl, GL_FRAGMENT_SHADER, fs);
  gl.glAttachShader(p, v);
  gl.glAttachShader(p, f);
  gl.glLinkProgram(p);
  GLint ok = 0;
  gl.glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    gl.glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("render: program does not link: ") + log);
  }
  gl.glDeleteShader(v);
  gl.glDeleteShader(f);
  return p;
}

// per-instance data of both passes
struct Instance {
  float x, y, z, cos_yaw;     // [m] relative to the scene origin
  float sx, sy, sz, sin_yaw;  // [m] scale of the unit mesh
  uint8_t r, g, b, a;         // tint
};
static_assert(sizeof(Instance) == 36);
constexpr Instance kIdentity{0, 0, 0, 1, 1, 1, 1, 0, 255, 255, 255, 255};

Instance Place(float x, float y, float z, double yaw, float sx, float sy, float sz,
               const uint8_t* rgb = nullptr) {
  Instance i{x,   y,   z,   static_cast<float>(std::cos(yaw)),
             sx,  sy,  sz,  static_cast<float>(std::sin(yaw)),
             255, 255, 255, 255};
  if (rgb) {
    i.r = rgb[0];
    i.g = rgb[1];
    i.b = rgb[2];
  }
  return i;
}

// a light link's state, by colour: 0 off, 1 red, 2 amber, 3 green
int LightColour(Light state) { return static_cast<int>(ShowsColour(state)); }

// a signal lamp seen off its axis: full colour within 30 deg, dark beyond 50 (its visor)
const double kBeamCos = std::cos(30.0 * kPi / 180.0);
const double kVisorCos = std::cos(50.0 * kPi / 180.0);

// car paints: whites, silvers, greys, black, reds, blues, greens, beige, yellow, orange
constexpr uint8_t kPaints[][3] = {{232, 232, 228}, {200, 202, 205}, {150, 152, 156}, {92, 94, 98},
                                  {34, 34, 38},    {170, 28, 30},   {120, 20, 26},   {30, 60, 140},
                                  {60, 100, 170},  {28, 36, 70},    {40, 90, 60},    {190, 170, 130},
                                  {220, 180, 40},  {235, 120, 30}};
constexpr uint8_t kClothes[][3] = {{200, 40, 40},   {40, 80, 180}, {230, 200, 60}, {40, 140, 70},
                                   {230, 230, 230}, {50, 50, 55},  {150, 60, 160}, {240, 130, 40}};

uint64_t Mix(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

struct Mat4 {
  float m[16];  // column-major
};

Mat4 Multiply(const double a[4][4], const double b[4][4]) {
  Mat4 out;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[r][k] * b[k][c];
      out.m[c * 4 + r] = static_cast<float>(s);
    }
  }
  return out;
}

// a linked program with its uniform locations looked up once
class Program {
 public:
  void Link(const Gl& gl, const std::string& vs, const std::string& fs) {
    gl_ = &gl;
    id_ = LinkProgram(gl, vs, fs);
  }
  GLuint id() const { return id_; }
  GLint operator[](const char* name) {
    auto it = loc_.find(name);
    if (it != loc_.end()) return it->second;
    return loc_[name] = gl_->glGetUniformLocation(id_, name);
  }

 private:
  const Gl* gl_ = nullptr;
  GLuint id_ = 0;
  std::unordered_map<std::string, GLint> loc_;
};

// a tileable cloud-cover texture (value noise, three octaves), made once
std::vector<uint8_t> CloudTexture(int size) {
  const auto lattice = [](int x, int y, int period) {
    x = ((x % period) + period) % period;
    y = ((y % period) + period) % period;
    uint64_t h =
        Mix(static_cast<uint64_t>(x) * 73856093ULL ^ static_cast<uint64_t>(y) * 19349663ULL ^ 0x5bd1e995ULL);
    return static_cast<double>(h >> 11) * 0x1.0p-53;
  };
  std::vector<uint8_t> out(static_cast<size_t>(size) * size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      double v = 0.0, amp = 0.55, total = 0.0;
      for (int period : {4, 8, 16, 32}) {
        const double fx = static_cast<double>(x) * period / size, fy = static_cast<double>(y) * period / size;
        const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
        double ux = fx - ix, uy = fy - iy;
        ux = ux * ux * (3 - 2 * ux);
        uy = uy * uy * (3 - 2 * uy);
        const double a = lattice(ix, iy, period), b = lattice(ix + 1, iy, period);
        const double c = lattice(ix, iy + 1, period), d = lattice(ix + 1, iy + 1, period);
        v += amp * ((a + (b - a) * ux) * (1 - uy) + (c + (d - c) * ux) * uy);
        total += amp;
        amp *= 0.5;
      }
      out[static_cast<size_t>(y) * size + x] = static_cast<uint8_t>(std::clamp(v / total, 0.0, 1.0) * 255.0);
    }
  }
  return out;
}

}  // namespace

struct Renderer::Impl {
  RenderConfig config;
  const Condition* condition = nullptr;
  std::shared_ptr<const map::RoadNetwork> net;
  StaticScene scene;
  GlContext ctx;
  double vehicle_length = 4.8, vehicle_width = 1.85;  // the ego's footprint [m]

  // BEV
  Program bev_prog;
  GLuint bev_vao = 0, bev_vbo = 0, bev_fbo = 0, bev_rb = 0;
  int bev_quad_first = 0;
  // camera
  Program sky_prog, rain_prog;
  enum LitFlags { kInstanced = 1, kFacade = 2, kNight = 4, kWet = 8 };
  std::unordered_map<int, Program> lit_programs;  // compiled on first use
  GLuint lit_vbo = 0;                             // per static vertex: lit colour, reflectivity
  const Condition* baked = nullptr;               // the condition lit_vbo holds
  size_t lit_vertices = 0;
  std::vector<uint16_t> lit;

  Program& Lit(int flags) {
    Program& p = lit_programs[flags];
    if (!p.id()) {
      std::string d = "#version 330 core\n";
      if (flags & kInstanced) d += "#define INSTANCED 1\n";
      if (flags & kFacade) d += "#define FACADE 1\n";
      if (flags & kNight) d += "#define NIGHT 1\n";
      if (flags & kWet) d += "#define WET 1\n";
      p.Link(ctx.gl(), d + kCommon + kLitVertex,
             d + kCommon + ((flags & kFacade) ? kFacadeFragment : kLitFragment));
    }
    return p;
  }

  // lights the static vertices for the condition, as the instanced shader lights its meshes
  void BakeLight(const Condition& c) {
    if (baked == &c) return;
    baked = &c;
    const float el = static_cast<float>(c.sun_elevation_deg * kPi / 180.0);
    const float az = static_cast<float>(c.sun_azimuth_deg * kPi / 180.0);
    const float sun[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
    const float wet = static_cast<float>(c.wetness);
    lit.assign(lit_vertices * 4, 0);
    const auto q = [](float v) { return static_cast<uint16_t>(std::clamp(v, 0.0f, 1.0f) * 65535.0f + 0.5f); };
    for (size_t i = 0; i < scene.mesh.size(); ++i) {
      const MeshVertex& v = scene.mesh[i];
      const float n[3] = {v.nx / 127.0f, v.ny / 127.0f, v.nz / 127.0f};
      float albedo[3] = {v.r / 255.0f, v.g / 255.0f, v.b / 255.0f};
      float darken = 1.0f, spec = 0.0f;
      switch (v.material) {
        case kMatAsphalt:
          darken = 1.0f - 0.45f * wet, spec = 0.4f * wet;
          break;
        case kMatMarking:
          darken = 1.0f - 0.25f * wet, spec = 0.25f * wet;
          break;
        case kMatConcrete:
          darken = 1.0f - 0.25f * wet, spec = 0.12f * wet;
          break;
        case kMatGround:
          darken = 1.0f - 0.25f * wet;
          break;
        default:
          break;
      }
      const float ndl = std::max(0.0f, n[0] * sun[0] + n[1] * sun[1] + n[2] * sun[2]);
      const float up = 0.55f + 0.45f * n[2], down = 0.5f - 0.5f * n[2];
      const float light[3] = {c.ambient.r * up + c.ground_bounce.r * down + c.sun_color.r * ndl,
                              c.ambient.g * up + c.ground_bounce.g * down + c.sun_color.g * ndl,
                              c.ambient.b * up + c.ground_bounce.b * down + c.sun_color.b * ndl};
      for (int k = 0; k < 3; ++k) lit[4 * i + k] = q(albedo[k] * darken * light[k] / 2.0f);
      // facades keep the light itself there, for their windows
      lit[4 * i + 3] = v.material == kMatBuilding ? q((light[0] + light[1] + light[2]) / 6.0f) : q(spec);
    }
    const Gl& gl = ctx.gl();
    gl.glBindBuffer(GL_ARRAY_BUFFER, lit_vbo);
    gl.glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(lit.size() * sizeof(uint16_t)),
                       lit.data());
  }
  GLuint cam_vao = 0, cam_vbo = 0, cam_ibo = 0, sky_vao = 0, sky_vbo = 0;
  std::vector<const void*> offsets;  // per-frame draw ranges as index buffer offsets
  Range car_mesh, box_mesh, far_mesh, ped_mesh, lamp_mesh;
  static constexpr int kCloud = 128;  // cloud-cover texture (sampled on the CPU for the sky)
  std::vector<uint8_t> clouds;
  struct SkyVertex {
    float x, y, r, g, b;
  };
  std::vector<SkyVertex> sky;
  struct Target {
    int w = 0, h = 0;
    GLuint fbo = 0, color = 0, depth = 0;
  };
  std::vector<Target> targets;
  // instances, shared by both passes
  GLuint inst_vbo = 0;
  // per-frame scratch (kept to avoid allocating)
  std::vector<Instance> inst;
  std::vector<GLint> firsts;
  std::vector<GLsizei> counts;
  std::vector<int> tl_state;  // scene tl index -> index into WorldState::lights
  std::vector<int> visible;
  RenderProfile prof;

  // with profiling on, waits for the GPU work so far and adds the time since the last lap
  void Lap(Timer* t, double* into) {
    if (!config.profile) return;
    ctx.gl().glFinish();
    *into += t->Seconds();
    t->Reset();
  }

  Impl(const sim::WorldModel& model, const RenderConfig& c)
      : config(c), net(model.net), scene(BuildStaticScene(*model.net, model.path, c.bev)) {
    condition = &FindCondition(config.condition.empty() ? model.route.condition : config.condition);
    vehicle_length = model.vehicle.length_m;
    vehicle_width = model.vehicle.width_m;
    const Gl& gl = ctx.gl();
    SetupBev(gl);
    SetupCamera(gl);
    gl.glGenBuffers(1, &inst_vbo);
    // instance attributes of both vertex arrays come from the one instance buffer
    for (GLuint vao : {bev_vao, cam_vao}) {
      gl.glBindVertexArray(vao);
      gl.glBindBuffer(GL_ARRAY_BUFFER, inst_vbo);
      gl.glBufferData(GL_ARRAY_BUFFER, sizeof(Instance), &kIdentity, GL_STREAM_DRAW);
      gl.glEnableVertexAttribArray(3);
      gl.glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), reinterpret_cast<void*>(0));
      gl.glVertexAttribDivisor(3, 1);
      gl.glEnableVertexAttribArray(4);
      gl.glVertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), reinterpret_cast<void*>(16));
      gl.glVertexAttribDivisor(4, 1);
      if (vao == cam_vao) {
        gl.glEnableVertexAttribArray(5);
        gl.glVertexAttribPointer(5, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Instance),
                                 reinterpret_cast<void*>(32));
        gl.glVertexAttribDivisor(5, 1);
      }
    }
    gl.glBindVertexArray(0);
    targets.resize(config.cameras.size());
    for (const CameraConfig& cam : config.cameras) {
      if (cam.width_px <= 0 || cam.height_px <= 0 || cam.fov_deg <= 0 || cam.fov_deg >= 175 ||
          cam.near_m <= 0 || cam.far_m <= cam.near_m) {
        throw InputError("camera '" + cam.name +
                         "': width_px and height_px must be > 0, fov_deg in (0, 175), 0 < near_m < far_m");
      }
    }
    CheckError("set-up");
  }

  void CheckError(const char* where) const {
    const GLenum e = ctx.gl().glGetError();
    if (e != GL_NO_ERROR)
      throw std::runtime_error(std::string("render: OpenGL error ") + std::to_string(e) + " in " + where);
  }

  void SetupBev(const Gl& gl) {
    const BevConfig& b = config.bev;
    if (b.width_px <= 0 || b.height_px <= 0 || b.pixels_per_m <= 0) {
      throw InputError("bev: width_px, height_px and pixels_per_m must be > 0");
    }
    bev_prog.Link(gl, kBevVertex, kBevFragment);
    // static triangles, then a unit quad for instances
    std::vector<V2> verts = scene.bev_vertices;
    bev_quad_first = static_cast<int>(verts.size());
    for (V2 p : {V2{-0.5f, -0.5f}, V2{0.5f, -0.5f}, V2{0.5f, 0.5f}, V2{-0.5f, -0.5f}, V2{0.5f, 0.5f},
                 V2{-0.5f, 0.5f}}) {
      verts.push_back(p);
    }
    gl.glGenVertexArrays(1, &bev_vao);
    gl.glBindVertexArray(bev_vao);
    gl.glGenBuffers(1, &bev_vbo);
    gl.glBindBuffer(GL_ARRAY_BUFFER, bev_vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(V2)), verts.data(),
                    GL_STATIC_DRAW);
    gl.glEnableVertexAttribArray(0);
    gl.glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(V2), nullptr);
    // the target: one 8-bit channel, the BEV channels stacked vertically
    gl.glGenRenderbuffers(1, &bev_rb);
    gl.glBindRenderbuffer(GL_RENDERBUFFER, bev_rb);
    gl.glRenderbufferStorage(GL_RENDERBUFFER, GL_R8, b.width_px, b.height_px * kBevChannelCount);
    gl.glGenFramebuffers(1, &bev_fbo);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, bev_fbo);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, bev_rb);
    if (gl.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("render: the BEV framebuffer is incomplete");
    }
  }

  void SetupCamera(const Gl& gl) {
    const std::string v = "#version 330 core\n";
    sky_prog.Link(gl, kSkyVertex, kSkyFragment);
    rain_prog.Link(gl, kRainVertex, kRainFragment);
    std::vector<MeshVertex> verts = scene.mesh;
    const auto append = [&](const std::vector<MeshVertex>& m) {
      const Range r{static_cast<int>(verts.size()), static_cast<int>(m.size())};
      verts.insert(verts.end(), m.begin(), m.end());
      return r;
    };
    car_mesh = append(CarMesh());
    box_mesh = append(BoxMesh(kMatPaint));
    far_mesh = append(FarVehicleMesh());
    ped_mesh = append(PedestrianMesh());
    lamp_mesh = append(LampMesh());
    // indices: each triangle corner points to the first identical vertex of its cell's range
    // (or its mesh), so that llvmpipe's vertex cache shades a shared vertex once; index i
    // stands where vertex i stood, so ranges of vertices are ranges of indices
    std::vector<uint32_t> indices(verts.size());
    {
      std::vector<std::pair<int, int>> spans;  // [first, end) that may share vertices
      const auto add_table = [&](const std::vector<Range>& t) {
        for (const Range& r : t) {
          if (r.count) spans.push_back({r.first, r.first + r.count});
        }
      };
      add_table(scene.main_ranges);
      add_table(scene.detail_ranges);
      add_table(scene.facade_ranges);
      for (const Range& r : {car_mesh, box_mesh, far_mesh, ped_mesh, lamp_mesh})
        spans.push_back({r.first, r.first + r.count});
      for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<uint32_t>(i);
      std::unordered_map<std::string, uint32_t> seen;
      for (const auto& [b, e] : spans) {
        seen.clear();
        for (int i = b; i < e; ++i) {
          const std::string key(reinterpret_cast<const char*>(&verts[i]), sizeof(MeshVertex));
          indices[i] = seen.emplace(key, static_cast<uint32_t>(i)).first->second;
        }
      }
    }
    gl.glGenVertexArrays(1, &cam_vao);
    gl.glBindVertexArray(cam_vao);
    gl.glGenBuffers(1, &cam_ibo);
    gl.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, cam_ibo);
    gl.glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
                    indices.data(), GL_STATIC_DRAW);
    gl.glGenBuffers(1, &cam_vbo);
    gl.glBindBuffer(GL_ARRAY_BUFFER, cam_vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(MeshVertex)), verts.data(),
                    GL_STATIC_DRAW);
    gl.glEnableVertexAttribArray(0);
    gl.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(MeshVertex), reinterpret_cast<void*>(0));
    gl.glEnableVertexAttribArray(1);
    gl.glVertexAttribPointer(1, 3, GL_BYTE, GL_TRUE, sizeof(MeshVertex), reinterpret_cast<void*>(12));
    gl.glEnableVertexAttribArray(2);
    gl.glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(MeshVertex),
                             reinterpret_cast<void*>(16));
    // the static vertices' light, baked per condition (BakeLight); zero for the instanced meshes
    gl.glGenBuffers(1, &lit_vbo);
    gl.glBindBuffer(GL_ARRAY_BUFFER, lit_vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * 4 * sizeof(uint16_t)), nullptr,
                    GL_STATIC_DRAW);
    gl.glEnableVertexAttribArray(6);
    gl.glVertexAttribPointer(6, 4, GL_UNSIGNED_SHORT, GL_TRUE, 4 * sizeof(uint16_t), nullptr);
    lit_vertices = verts.size();
    // the sky's vertex array (positions and colours written per frame)
    clouds = CloudTexture(kCloud);
    gl.glGenVertexArrays(1, &sky_vao);
    gl.glBindVertexArray(sky_vao);
    gl.glGenBuffers(1, &sky_vbo);
    gl.glBindBuffer(GL_ARRAY_BUFFER, sky_vbo);
    gl.glEnableVertexAttribArray(0);
    gl.glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(SkyVertex), reinterpret_cast<void*>(0));
    gl.glEnableVertexAttribArray(1);
    gl.glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(SkyVertex), reinterpret_cast<void*>(8));
  }

  // cloud cover in a direction (bilinear, tiled), as the sky shader used to compute it
  double CloudCover(double u, double v) const {
    u *= kCloud;
    v *= kCloud;
    const double fu = std::floor(u), fv = std::floor(v);
    const int x0 = static_cast<int>(fu), y0 = static_cast<int>(fv);
    const auto at = [&](int x, int y) {
      x = ((x % kCloud) + kCloud) % kCloud;
      y = ((y % kCloud) + kCloud) % kCloud;
      return clouds[static_cast<size_t>(y) * kCloud + x] / 255.0;
    };
    const double a = u - fu, b = v - fv;
    return (at(x0, y0) * (1 - a) + at(x0 + 1, y0) * a) * (1 - b) +
           (at(x0, y0 + 1) * (1 - a) + at(x0 + 1, y0 + 1) * a) * b;
  }

  // the sky's colour seen along a direction (unit vector, map frame)
  Rgb SkyColour(const Condition& c, const double d[3], const float sun[3]) const {
    const double t = std::clamp(d[2] * 1.6, 0.0, 1.0);
    double col[3] = {c.sky_horizon.r + t * (c.sky_zenith.r - c.sky_horizon.r),
                     c.sky_horizon.g + t * (c.sky_zenith.g - c.sky_horizon.g),
                     c.sky_horizon.b + t * (c.sky_zenith.b - c.sky_horizon.b)};
    if (c.sun_disc) {
      const double s = std::max(0.0, d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]);
      double s16 = s * s;
      s16 *= s16;
      s16 *= s16;
      s16 *= s16;
      const double glow = 0.35 * s16;
      col[0] += glow * c.sun_color.r;
      col[1] += glow * c.sun_color.g;
      col[2] += glow * c.sun_color.b;
    }
    if (c.clouds > 0.0 && d[2] > 0.0) {
      const double k = 0.25 / (d[2] + 0.08);
      const double v = CloudCover(d[0] * k, d[1] * k);
      const double e0 = 1.0 - c.clouds, e1 = 1.0 - 0.4 * c.clouds;
      const double x = std::clamp((v - e0) / std::max(e1 - e0, 1e-6), 0.0, 1.0);
      const double up = std::clamp(d[2] / 0.12, 0.0, 1.0);
      const double cover = x * x * (3 - 2 * x) * up * up * (3 - 2 * up) * 0.85;
      const double grey = (c.sky_horizon.r + c.sky_horizon.g + c.sky_horizon.b) / 3.0 * 1.15;
      const double cloud[3] = {0.4 * c.sky_horizon.r + 0.6 * grey, 0.4 * c.sky_horizon.g + 0.6 * grey,
                               0.4 * c.sky_horizon.b + 0.6 * grey};
      for (int k3 = 0; k3 < 3; ++k3) col[k3] += cover * (cloud[k3] - col[k3]);
    }
    const double fog = 1.0 - std::exp(-c.fog_density_per_m * 60.0);
    col[0] += fog * (c.fog_color.r - col[0]);
    col[1] += fog * (c.fog_color.g - col[1]);
    col[2] += fog * (c.fog_color.b - col[2]);
    return {static_cast<float>(col[0] * c.exposure), static_cast<float>(col[1] * c.exposure),
            static_cast<float>(col[2] * c.exposure)};
  }

  Target& CameraTarget(size_t index) {
    const CameraConfig& c = config.cameras[index];
    Target& t = targets[index];
    if (t.fbo && t.w == c.width_px && t.h == c.height_px) return t;
    const Gl& gl = ctx.gl();
    if (!t.fbo) {
      gl.glGenFramebuffers(1, &t.fbo);
      gl.glGenRenderbuffers(1, &t.color);
      gl.glGenRenderbuffers(1, &t.depth);
    }
    t.w = c.width_px;
    t.h = c.height_px;
    gl.glBindRenderbuffer(GL_RENDERBUFFER, t.color);
    gl.glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, t.w, t.h);
    gl.glBindRenderbuffer(GL_RENDERBUFFER, t.depth);
    gl.glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, t.w, t.h);
    gl.glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.color);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
    if (gl.glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("render: the camera framebuffer is incomplete");
    }
    return t;
  }

  // which scene light each tl id is, refreshed when the lights change shape
  size_t matched_lights = static_cast<size_t>(-1);  // WorldState::lights.size() when tl_state was made
  void MatchLights(const std::vector<LightState>& lights) {
    bool ok = tl_state.size() == scene.tl_ids.size() && matched_lights == lights.size();
    for (size_t i = 0; ok && i < tl_state.size(); ++i) {
      const int k = tl_state[i];
      ok = k < 0 || (k < static_cast<int>(lights.size()) && lights[k].id == scene.tl_ids[i]);
    }
    if (ok) return;
    matched_lights = lights.size();
    tl_state.assign(scene.tl_ids.size(), -1);
    for (size_t i = 0; i < scene.tl_ids.size(); ++i) {
      for (size_t k = 0; k < lights.size(); ++k) {
        if (lights[k].id == scene.tl_ids[i]) tl_state[i] = static_cast<int>(k);
      }
    }
  }
  Light LinkState(const std::vector<LightState>& lights, LightLink link) const {
    if (link.tl < 0 || link.tl >= static_cast<int>(tl_state.size())) return Light::kOff;
    const int k = tl_state[link.tl];
    if (k < 0 || k >= static_cast<int>(lights.size()) || link.link < 0 ||
        link.link >= static_cast<int>(lights[k].state.size())) {
      return Light::kOff;
    }
    return lights[k].state[link.link];
  }

  // cells within a box (relative to the origin), into `visible`, in buffer order
  void CellsIn(Vec2 lo, Vec2 hi) {
    visible.clear();
    const int x0 = std::max(0, static_cast<int>(std::floor(lo.x / scene.cell_m)));
    const int y0 = std::max(0, static_cast<int>(std::floor(lo.y / scene.cell_m)));
    const int x1 = std::min(scene.nx - 1, static_cast<int>(std::floor(hi.x / scene.cell_m)));
    const int y1 = std::min(scene.ny - 1, static_cast<int>(std::floor(hi.y / scene.cell_m)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) visible.push_back(scene.Cell(x, y));
    }
    std::sort(visible.begin(), visible.end());
  }

  // appends the draw ranges of the visible cells, merged into contiguous runs;
  // with `near_m` > 0 only cells that near `at`, with `near_m` < 0 only the
  // others (farther than -near_m); runs nearest first if `front_to_back`
  struct Run {
    GLint first;
    GLsizei count;
    double key;
  };
  std::vector<Run> runs;
  void Ranges(const Range* table, Vec2 at = {}, double near_m = 0.0, bool front_to_back = false) {
    runs.clear();
    const double reach = scene.cell_m * 0.7072 + scene.mesh_margin_m;
    for (int c : visible) {
      const Range& r = table[c];
      if (!r.count) continue;
      const double d = Norm(scene.CellCentre(c) - at);
      if (near_m > 0.0 && d > near_m + reach) continue;
      if (near_m < 0.0 && d <= -near_m + reach) continue;
      // a gap of a few triangles costs less to draw (the clipper drops them) than a separate draw
      constexpr GLint kGap = 3 * 24;
      if (!runs.empty() && r.first >= runs.back().first + runs.back().count &&
          r.first - (runs.back().first + runs.back().count) <= kGap) {
        runs.back().count = r.first + r.count - runs.back().first;
        runs.back().key = std::min(runs.back().key, d);
      } else {
        runs.push_back({r.first, r.count, d});
      }
    }
    // near runs first: what they hide is rejected by the depth test before shading
    if (front_to_back)
      std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.key < b.key; });
    for (const Run& r : runs) {
      firsts.push_back(r.first);
      counts.push_back(r.count);
    }
  }

  void UploadInstances() {
    const Gl& gl = ctx.gl();
    gl.glBindBuffer(GL_ARRAY_BUFFER, inst_vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(inst.size() * sizeof(Instance)), inst.data(),
                    GL_STREAM_DRAW);
  }

  // ------------------------------------------------------------------ BEV
  void RenderBev(const sim::WorldState& state, BevImage* out) {
    Timer timer;
    ctx.MakeCurrent();
    const Gl& gl = ctx.gl();
    const BevConfig& b = config.bev;
    const int W = b.width_px, H = b.height_px;
    const Pose2 ego{state.ego.pose.x - scene.origin.x, state.ego.pose.y - scene.origin.y,
                    state.ego.pose.yaw_rad};

    // the view's corners in the map (relative to the origin) give the cells to draw
    const double ppm = b.pixels_per_m;
    const double ahead = b.ego_row_fraction * H / ppm, behind = (1.0 - b.ego_row_fraction) * H / ppm;
    const double left = b.ego_col_fraction * W / ppm, right = (1.0 - b.ego_col_fraction) * W / ppm;
    Vec2 lo{1e18, 1e18}, hi{-1e18, -1e18};
    for (Vec2 corner : {Vec2{ahead, left}, Vec2{ahead, -right}, Vec2{-behind, left}, Vec2{-behind, -right}}) {
      const Vec2 w = ego.ToWorld(corner);
      lo = {std::min(lo.x, w.x), std::min(lo.y, w.y)};
      hi = {std::max(hi.x, w.x), std::max(hi.y, w.y)};
    }
    const Vec2 lo_view = lo, hi_view = hi;
    const double m = scene.bev_margin_m;
    CellsIn(lo - Vec2{m, m}, hi + Vec2{m, m});

    // moving things into the instance buffer (slot 0 is the identity for static draws)
    inst.clear();
    inst.push_back(kIdentity);
    const auto in_view = [&](double x, double y, double r) {
      return x + r >= lo_view.x && x - r <= hi_view.x && y + r >= lo_view.y && y - r <= hi_view.y;
    };
    std::array<int, 3> bar_first{}, bar_count{};
    MatchLights(state.lights);
    for (int colour = 1; colour <= 3; ++colour) {
      bar_first[colour - 1] = static_cast<int>(inst.size());
      for (const LightBar& bar : scene.bars) {
        if (!in_view(bar.x, bar.y, 4.0)) continue;
        if (LightColour(LinkState(state.lights, bar.link)) != colour) continue;
        inst.push_back(Place(bar.x, bar.y, 0, bar.yaw, bar.along, bar.across, 1));
      }
      bar_count[colour - 1] = static_cast<int>(inst.size()) - bar_first[colour - 1];
    }
    const int veh_first = static_cast<int>(inst.size());
    for (const Actor& a : state.actors) {
      if (a.kind == ActorKind::kPedestrian) continue;
      const float x = static_cast<float>(a.pose.x - scene.origin.x),
                  y = static_cast<float>(a.pose.y - scene.origin.y);
      if (!in_view(x, y, std::max(a.length_m, a.width_m))) continue;
      inst.push_back(
          Place(x, y, 0, a.pose.yaw_rad, static_cast<float>(a.length_m), static_cast<float>(a.width_m), 1));
    }
    const int veh_count = static_cast<int>(inst.size()) - veh_first;
    const int ped_first = static_cast<int>(inst.size());
    constexpr float kPedMin_m = 1.0f;  // so that a pedestrian covers some pixels
    for (const Actor& a : state.actors) {
      if (a.kind != ActorKind::kPedestrian) continue;
      const float x = static_cast<float>(a.pose.x - scene.origin.x),
                  y = static_cast<float>(a.pose.y - scene.origin.y);
      if (!in_view(x, y, 2.0)) continue;
      inst.push_back(Place(x, y, 0, a.pose.yaw_rad, std::max(kPedMin_m, static_cast<float>(a.length_m)),
                           std::max(kPedMin_m, static_cast<float>(a.width_m)), 1));
    }
    const int ped_count = static_cast<int>(inst.size()) - ped_first;
    const int ego_first = static_cast<int>(inst.size());
    inst.push_back(Place(static_cast<float>(ego.x), static_cast<float>(ego.y), 0, ego.yaw_rad,
                         static_cast<float>(vehicle_length), static_cast<float>(vehicle_width), 1));

    gl.glBindFramebuffer(GL_FRAMEBUFFER, bev_fbo);
    gl.glDisable(GL_DEPTH_TEST);
    gl.glDisable(GL_BLEND);
    gl.glDisable(GL_CULL_FACE);
    gl.glViewport(0, 0, W, H * kBevChannelCount);
    gl.glClearColor(0, 0, 0, 0);
    gl.glClear(GL_COLOR_BUFFER_BIT);
    gl.glUseProgram(bev_prog.id());
    gl.glUniform4f(bev_prog["u_ego"], static_cast<float>(ego.x), static_cast<float>(ego.y),
                   static_cast<float>(std::cos(ego.yaw_rad)), static_cast<float>(std::sin(ego.yaw_rad)));
    gl.glUniform3f(bev_prog["u_px"], static_cast<float>(ppm), static_cast<float>(b.ego_col_fraction * W),
                   static_cast<float>(b.ego_row_fraction * H));
    gl.glUniform2f(bev_prog["u_size"], static_cast<float>(W), static_cast<float>(H));
    gl.glBindVertexArray(bev_vao);
    UploadInstances();

    // static layers, each into its channel
    const int cells = scene.cell_count();
    const GLint u_value = bev_prog["u_value"];
    for (int l = 0; l < kBevLayerCount; ++l) {
      firsts.clear();
      counts.clear();
      Ranges(&scene.bev_ranges[static_cast<size_t>(l) * cells]);
      if (firsts.empty()) continue;
      gl.glViewport(0, kBevLayers[l].channel * H, W, H);
      gl.glUniform1f(u_value, kBevLayers[l].value / 255.0f);
      gl.glMultiDrawArrays(GL_TRIANGLES, firsts.data(), counts.data(), static_cast<GLsizei>(firsts.size()));
    }
    // moving things: unit quads placed by instances
    gl.glUniform1f(u_value, 1.0f);
    const auto quads = [&](int channel, int first, int count) {
      if (count <= 0) return;
      gl.glViewport(0, channel * H, W, H);
      gl.glDrawArraysInstancedBaseInstance(GL_TRIANGLES, bev_quad_first, 6, count,
                                           static_cast<GLuint>(first));
    };
    quads(kBevLightRed, bar_first[0], bar_count[0]);
    quads(kBevLightAmber, bar_first[1], bar_count[1]);
    quads(kBevLightGreen, bar_first[2], bar_count[2]);
    quads(kBevVehicle, veh_first, veh_count);
    quads(kBevPedestrian, ped_first, ped_count);
    quads(kBevEgo, ego_first, 1);

    out->channels = kBevChannelCount;
    out->height = H;
    out->width = W;
    out->data.resize(static_cast<size_t>(kBevChannelCount) * H * W);
    gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.glReadPixels(0, 0, W, H * kBevChannelCount, GL_RED, GL_UNSIGNED_BYTE, out->data.data());
    CheckError("RenderBev");
    ++prof.bev_frames;
    Lap(&timer, &prof.bev_s);
  }

  // --------------------------------------------------------------- camera
  void SetCommon(Program& p, const Condition& cond, const float sun[3]) {
    const Gl& gl = ctx.gl();
    gl.glUseProgram(p.id());
    gl.glUniform3f(p["u_sky_zenith"], cond.sky_zenith.r, cond.sky_zenith.g, cond.sky_zenith.b);
    gl.glUniform3f(p["u_sky_horizon"], cond.sky_horizon.r, cond.sky_horizon.g, cond.sky_horizon.b);
    gl.glUniform3f(p["u_sun_dir"], sun[0], sun[1], sun[2]);
    gl.glUniform3f(p["u_sun"], cond.sun_color.r, cond.sun_color.g, cond.sun_color.b);
    gl.glUniform3f(p["u_fog"], cond.fog_color.r, cond.fog_color.g, cond.fog_color.b);
    gl.glUniform1f(p["u_night"], cond.night ? 1.0f : 0.0f);
    gl.glUniform1f(p["u_exposure"], static_cast<float>(cond.exposure));
  }

  // visible cells: those near the ground wedge the camera sees, up to the haze's end
  // (what llvmpipe draws costs ~70 ns a triangle: the haze ends the view at 150 m)
  static constexpr double kFadeStart_m = 90.0, kFadeEnd_m = 150.0;
  static constexpr double kDetail_m = 55.0;     // markings, kerbs and signals: not drawn farther (~1 px)
  static constexpr double kCarDetail_m = 40.0;  // farther vehicles are single boxes
  static constexpr double kWindows_m = 60.0;    // farther facades have their windows averaged

  // what the steps of one camera frame share
  struct CameraView {
    const CameraConfig* cam = nullptr;
    Pose2 ego;                      // the ego, relative to the scene origin
    Vec2 at;                        // [m] the camera on the ground, relative to the origin
    double yaw = 0.0;               // [rad] its heading
    double F[3], R[3], U[3], P[3];  // forward, right, up; its position [m]
    double aspect = 1.0, tan_x = 1.0, tan_y = 1.0;
    Mat4 view_proj;
    double reach = 0.0;                     // [m] how far it sees
    Vec2 f2, r2;                            // forward and right on the ground
    double half_fov = 0.0, tan_half = 0.0;  // half its field of view on the ground
    float sun[3];                           // towards the sun, map frame
  };
  // the instance buffer's groups of one camera frame
  enum VehicleGroup { kNearCar, kNearBox, kFar };
  struct CameraInstances {
    std::array<int, 3> veh_first{}, veh_count{};  // [VehicleGroup]
    int ped_first = 0, ped_count = 0, lamp_first = 0, lamp_count = 0;
  };

  void RenderCamera(const sim::WorldState& state, size_t index, Image* out) {
    if (index >= config.cameras.size()) throw std::out_of_range("render: no camera " + std::to_string(index));
    Timer timer;
    ctx.MakeCurrent();
    const Gl& gl = ctx.gl();
    const CameraConfig& cam = config.cameras[index];
    Target& target = CameraTarget(index);
    const Condition& cond = *condition;
    const CameraView view = ViewOf(state, cam, cond);
    CullCells(view);

    // instances: vehicles (near ones detailed), pedestrians, signal lamps
    inst.clear();
    inst.push_back(kIdentity);
    CameraInstances groups;
    PlaceVehicles(state, view, &groups);
    PlacePedestrians(state, view, &groups);
    PlaceLamps(state, view, &groups);

    // state: depth, blending (shadows, rain), back faces culled (the flip makes front faces clockwise)
    gl.glBindFramebuffer(GL_FRAMEBUFFER, target.fbo);
    gl.glViewport(0, 0, target.w, target.h);
    gl.glEnable(GL_DEPTH_TEST);
    gl.glDepthFunc(GL_LESS);
    gl.glDepthMask(GL_TRUE);
    gl.glClearDepth(1.0);
    gl.glClear(GL_DEPTH_BUFFER_BIT);
    gl.glDisable(GL_BLEND);
    gl.glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.glEnable(GL_CULL_FACE);
    gl.glCullFace(GL_BACK);
    gl.glFrontFace(GL_CW);
    gl.glBindVertexArray(cam_vao);
    UploadInstances();

    ++prof.camera_frames;
    prof.camera_instances += static_cast<int64_t>(inst.size()) - 1;
    Lap(&timer, &prof.camera_prepare_s);
    GLuint query = 0;
    if (config.profile) {
      gl.glGenQueries(1, &query);
      gl.glBeginQuery(GL_CLIPPING_OUTPUT_PRIMITIVES_ARB, query);
    }
    DrawSurfaces(view, cond, groups, &timer);
    if (config.profile) {
      gl.glEndQuery(GL_CLIPPING_OUTPUT_PRIMITIVES_ARB);
      GLuint n = 0;
      gl.glGetQueryObjectuiv(query, GL_QUERY_RESULT, &n);
      prof.camera_rasterised += n;
    }
    // the sky and the ground fill what nothing covered
    gl.glDisable(GL_CULL_FACE);
    gl.glDisable(GL_BLEND);
    gl.glDepthFunc(GL_LEQUAL);
    gl.glDepthMask(GL_FALSE);
    DrawBackground(view, cond);
    DrawRain(state, cond);
    gl.glDepthMask(GL_TRUE);
    Lap(&timer, &prof.camera_sky_s);

    out->Resize(target.w, target.h);
    gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.glReadPixels(0, 0, target.w, target.h, GL_RGB, GL_UNSIGNED_BYTE, out->rgb.data());
    CheckError("RenderCamera");
    Lap(&timer, &prof.camera_read_s);
  }

  // the camera's pose and projection in the map (relative to the origin), and the sun
  CameraView ViewOf(const sim::WorldState& state, const CameraConfig& cam, const Condition& cond) const {
    CameraView v;
    v.cam = &cam;
    v.ego =
        Pose2{state.ego.pose.x - scene.origin.x, state.ego.pose.y - scene.origin.y, state.ego.pose.yaw_rad};
    const Pose2& ego = v.ego;
    const Vec2 at = v.at = ego.ToWorld({cam.x_m, cam.y_m});
    const double yaw = v.yaw = ego.yaw_rad + cam.yaw_deg * kPi / 180.0, pitch = cam.pitch_deg * kPi / 180.0;
    double *F = v.F, *R = v.R, *U = v.U, *P = v.P;
    F[0] = std::cos(pitch) * std::cos(yaw), F[1] = std::cos(pitch) * std::sin(yaw), F[2] = std::sin(pitch);
    R[0] = std::sin(yaw), R[1] = -std::cos(yaw), R[2] = 0.0;
    U[0] = R[1] * F[2] - R[2] * F[1], U[1] = R[2] * F[0] - R[0] * F[2], U[2] = R[0] * F[1] - R[1] * F[0];
    P[0] = at.x, P[1] = at.y, P[2] = cam.z_m;
    v.aspect = static_cast<double>(cam.width_px) / cam.height_px;
    const double tan_x = v.tan_x = std::tan(cam.fov_deg * kPi / 360.0), tan_y = v.tan_y = tan_x / v.aspect;
    const double n = cam.near_m, f = cam.far_m;
    const auto dot3 = [](const double* a, const double* b) {
      return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    };
    const double view[4][4] = {{R[0], R[1], R[2], -dot3(R, P)},
                               {U[0], U[1], U[2], -dot3(U, P)},
                               {-F[0], -F[1], -F[2], dot3(F, P)},
                               {0, 0, 0, 1}};
    // y flipped: GL row 0 is the first row read back, the top of the picture
    const double proj[4][4] = {{1.0 / tan_x, 0, 0, 0},
                               {0, -1.0 / tan_y, 0, 0},
                               {0, 0, (f + n) / (n - f), 2 * f * n / (n - f)},
                               {0, 0, -1, 0}};
    v.view_proj = Multiply(proj, view);
    v.reach = std::min(f, kFadeEnd_m);
    v.f2 = Vec2{std::cos(yaw), std::sin(yaw)}, v.r2 = Vec2{R[0], R[1]};
    v.half_fov = std::min(std::atan(tan_x), 85.0 * kPi / 180.0);
    v.tan_half = std::tan(v.half_fov);
    const float sun_el = static_cast<float>(cond.sun_elevation_deg * kPi / 180.0);
    const float sun_az = static_cast<float>(cond.sun_azimuth_deg * kPi / 180.0);
    v.sun[0] = std::cos(sun_el) * std::cos(sun_az);
    v.sun[1] = std::cos(sun_el) * std::sin(sun_az);
    v.sun[2] = std::sin(sun_el);
    return v;
  }

  // the cells near the ground wedge the camera sees, into `visible`
  void CullCells(const CameraView& v) {
    const Vec2 at = v.at, f2 = v.f2, r2 = v.r2;
    const double reach = v.reach, tan_half = v.tan_half;
    const double side = reach * tan_half + 1.0;
    Vec2 lo = at, hi = at;
    for (Vec2 c : {at + reach * f2 + side * r2, at + reach * f2 - side * r2, at - 5.0 * f2 + 5.0 * r2,
                   at - 5.0 * f2 - 5.0 * r2}) {
      lo = {std::min(lo.x, c.x), std::min(lo.y, c.y)};
      hi = {std::max(hi.x, c.x), std::max(hi.y, c.y)};
    }
    const double mm = scene.mesh_margin_m;
    CellsIn(lo - Vec2{mm, mm}, hi + Vec2{mm, mm});
    const double r = scene.cell_m * 0.7072 + mm;
    const double ct = std::cos(v.half_fov);
    size_t keep = 0;
    for (int c : visible) {
      const Vec2 d = scene.CellCentre(c) - at;
      const double fwd = Dot(d, f2), lat = std::abs(Dot(d, r2));
      if (fwd < -r || fwd > reach + r || lat > std::max(fwd, 0.0) * tan_half + r / ct) continue;
      visible[keep++] = c;
    }
    visible.resize(keep);
  }

  // whether a thing of radius r at (x, y) may be in view
  static bool Seen(const CameraView& v, double x, double y, double r) {
    const Vec2 d = Vec2{x, y} - v.at;
    const double fwd = Dot(d, v.f2);
    return fwd > -r && fwd < v.reach + r &&
           std::abs(Dot(d, v.r2)) < std::max(fwd, 0.0) * v.tan_half + r + 2.0;
  }

  // vehicles: near cars detailed, near trucks, buses and obstacles as boxes, far ones as plain boxes
  void PlaceVehicles(const sim::WorldState& state, const CameraView& v, CameraInstances* g) {
    const Vec2 at = v.at;
    for (int group = kNearCar; group <= kFar; ++group) {
      g->veh_first[group] = static_cast<int>(inst.size());
      for (const Actor& a : state.actors) {
        if (a.kind == ActorKind::kPedestrian) continue;
        const float x = static_cast<float>(a.pose.x - scene.origin.x),
                    y = static_cast<float>(a.pose.y - scene.origin.y);
        const bool big = a.kind == ActorKind::kStatic || a.length_m >= 7.0;
        const bool near = Norm(Vec2{x, y} - at) < kCarDetail_m;
        const int k = !near ? kFar : big ? kNearBox : kNearCar;
        if (k != group || !Seen(v, x, y, a.length_m)) continue;
        const auto& paint = a.kind == ActorKind::kStatic
                                ? kPaints[2]
                                : kPaints[Mix(static_cast<uint64_t>(a.handle)) % std::size(kPaints)];
        const float h = a.kind == ActorKind::kStatic ? 1.2f
                        : a.length_m >= 7.0          ? 3.2f
                        : a.length_m < 3.0           ? 1.3f
                                                     : 1.5f;
        inst.push_back(Place(x, y, 0, a.pose.yaw_rad, static_cast<float>(a.length_m),
                             static_cast<float>(std::max(a.width_m, 0.8)), h, paint));
      }
      g->veh_count[group] = static_cast<int>(inst.size()) - g->veh_first[group];
    }
  }

  void PlacePedestrians(const sim::WorldState& state, const CameraView& v, CameraInstances* g) {
    const Vec2 at = v.at;
    const int ped_first = static_cast<int>(inst.size());
    for (const Actor& a : state.actors) {
      if (a.kind != ActorKind::kPedestrian) continue;
      const float x = static_cast<float>(a.pose.x - scene.origin.x),
                  y = static_cast<float>(a.pose.y - scene.origin.y);
      if (Norm(Vec2{x, y} - at) > kDetail_m || !Seen(v, x, y, 1.0)) continue;
      const auto& cloth = kClothes[Mix(static_cast<uint64_t>(a.handle)) % std::size(kClothes)];
      // on a sidewalk (raised by its kerb) or on the road
      const bool raised = a.lane >= 0 && a.lane < static_cast<int>(net->lanes().size()) &&
                          !net->lanes()[a.lane].allows_car &&
                          net->edges()[net->lanes()[a.lane].edge].function != map::EdgeFunction::kCrossing;
      inst.push_back(Place(x, y, raised ? 0.15f : 0.0f, a.pose.yaw_rad,
                           std::max(0.3f, static_cast<float>(a.length_m)),
                           std::max(0.5f, static_cast<float>(a.width_m)), 1.75f, cloth));
    }
    g->ped_first = ped_first;
    g->ped_count = static_cast<int>(inst.size()) - ped_first;
  }

  void PlaceLamps(const sim::WorldState& state, const CameraView& v, CameraInstances* g) {
    const Vec2 at = v.at;
    const CameraConfig& cam = *v.cam;
    const int lamp_first = static_cast<int>(inst.size());
    MatchLights(state.lights);
    const double focal_px = cam.width_px / (2.0 * v.tan_x);
    for (const LightHead& head : scene.heads) {
      if (!Seen(v, head.x, head.y, 2.0)) continue;
      // the most permissive of the lane's links: green > amber > red > off
      int best = 0;
      for (const LightLink& link : head.links)
        best = std::max(best, LightColour(LinkState(state.lights, link)));
      const float cf = std::cos(head.facing), sf = std::sin(head.facing);
      const double dist = std::hypot(head.x - at.x, head.y - at.y);
      // a lamp shows its colour only to those in front of its head: the visor over it and the
      // lens's beam (signal standards specify the intensity out to ~27.5 deg either side) hide it
      // from the side, so the heads of the cross streets, seen obliquely, look dark
      const double off_axis = (cf * (at.x - head.x) + sf * (at.y - head.y)) / std::max(dist, 1e-6);
      const double beam = std::clamp((off_axis - kVisorCos) / (kBeamCos - kVisorCos), 0.0, 1.0);
      for (int lamp = 1; lamp <= 3; ++lamp) {
        static constexpr uint8_t kLit[4][3] = {{0, 0, 0}, {255, 40, 30}, {255, 170, 20}, {40, 255, 120}};
        const bool lit = lamp == best && beam > 0.0;
        const float k = lit ? static_cast<float>(0.1 + 0.9 * beam) : 0.1f;
        const uint8_t rgb[3] = {static_cast<uint8_t>(kLit[lamp][0] * k),
                                static_cast<uint8_t>(kLit[lamp][1] * k),
                                static_cast<uint8_t>(kLit[lamp][2] * k)};
        // a lit lamp never shrinks below ~1.5 px, as its glow would not
        const float size =
            lit ? static_cast<float>(0.26 + beam * (std::max(0.28, 1.5 * dist / focal_px) - 0.26)) : 0.26f;
        const float z = head.z + (lamp == 1 ? 0.36f : lamp == 2 ? 0.0f : -0.36f);
        inst.push_back(Place(head.x + 0.19f * cf, head.y + 0.19f * sf, z, head.facing, 1, size, size, rgb));
      }
    }
    g->lamp_first = lamp_first;
    g->lamp_count = static_cast<int>(inst.size()) - lamp_first;
  }

  // the lit shaders' uniforms for this frame
  void LitUniforms(Program& p, const CameraView& v, const Condition& cond) {
    const Gl& gl = ctx.gl();
    const Vec2 lamp_at = v.ego.ToWorld({vehicle_length / 2, 0.0});
    SetCommon(p, cond, v.sun);
    gl.glUniformMatrix4fv(p["u_view_proj"], 1, GL_FALSE, v.view_proj.m);
    gl.glUniform3f(p["u_cam"], static_cast<float>(v.P[0]), static_cast<float>(v.P[1]),
                   static_cast<float>(v.P[2]));
    gl.glUniform3f(p["u_ambient"], cond.ambient.r, cond.ambient.g, cond.ambient.b);
    gl.glUniform3f(p["u_bounce"], cond.ground_bounce.r, cond.ground_bounce.g, cond.ground_bounce.b);
    gl.glUniform1f(p["u_fog_density"], static_cast<float>(cond.fog_density_per_m));
    gl.glUniform2f(p["u_fade"], static_cast<float>(kFadeStart_m), static_cast<float>(kFadeEnd_m));
    gl.glUniform1f(p["u_wet"], static_cast<float>(cond.wetness));
    gl.glUniform3f(p["u_head_pos"], static_cast<float>(lamp_at.x), static_cast<float>(lamp_at.y), 0.7f);
    gl.glUniform3f(p["u_head_dir"], static_cast<float>(0.998 * std::cos(v.ego.yaw_rad)),
                   static_cast<float>(0.998 * std::sin(v.ego.yaw_rad)), -0.06f);
  }

  // the static ranges gathered in firsts/counts, in one call
  void DrawRanges() {
    if (firsts.empty()) return;
    offsets.resize(firsts.size());
    for (size_t i = 0; i < firsts.size(); ++i) {
      offsets[i] = reinterpret_cast<const void*>(static_cast<uintptr_t>(firsts[i]) * sizeof(uint32_t));
    }
    ctx.gl().glMultiDrawElements(GL_TRIANGLES, counts.data(), GL_UNSIGNED_INT, offsets.data(),
                                 static_cast<GLsizei>(firsts.size()));
  }
  // `count` instances of a mesh from instance `first`
  void DrawInstanced(const Range& mesh, int first, int count) {
    if (count <= 0) return;
    ctx.gl().glDrawElementsInstancedBaseInstance(
        GL_TRIANGLES, mesh.count, GL_UNSIGNED_INT,
        reinterpret_cast<const void*>(static_cast<uintptr_t>(mesh.first) * sizeof(uint32_t)), count,
        static_cast<GLuint>(first));
  }
  void CountSubmitted() {
    for (GLsizei c : counts) prof.camera_triangles += c / 3;
    prof.camera_draws += static_cast<int64_t>(counts.size());
  }

  // the map's surfaces and the moving things, lit
  void DrawSurfaces(const CameraView& v, const Condition& cond, const CameraInstances& g, Timer* timer) {
    const Gl& gl = ctx.gl();
    const Vec2 at = v.at;
    // facades first: what they hide is then rejected before shading
    BakeLight(cond);
    const int night = cond.night ? kNight : 0, wet = cond.wetness > 0.0 ? kWet : 0;
    Program& facade_prog = Lit(kFacade | night);
    LitUniforms(facade_prog, v, cond);
    firsts.clear();
    counts.clear();
    Ranges(scene.facade_ranges.data(), at, kWindows_m, true);
    DrawRanges();
    CountSubmitted();
    Lap(timer, &prof.camera_facades_s);
    // surfaces, details near the camera, the ground beyond the map, then the moving things
    LitUniforms(Lit(night | wet), v, cond);
    firsts.clear();
    counts.clear();
    Ranges(scene.main_ranges.data(), at, 0.0, true);
    Ranges(scene.detail_ranges.data(), at, kDetail_m, true);
    Ranges(scene.facade_ranges.data(), at, -kWindows_m, true);  // the far facades, windows averaged
    DrawRanges();
    CountSubmitted();
    // vehicles and pedestrians: their meshes start with a blob shadow (6 vertices), blended
    LitUniforms(Lit(kInstanced | night), v, cond);
    const auto body = [](Range r) { return Range{r.first + 6, r.count - 6}; };
    const auto shadow = [](Range r) { return Range{r.first, 6}; };
    DrawInstanced(body(car_mesh), g.veh_first[kNearCar], g.veh_count[kNearCar]);
    DrawInstanced(body(box_mesh), g.veh_first[kNearBox], g.veh_count[kNearBox]);
    DrawInstanced(body(far_mesh), g.veh_first[kFar], g.veh_count[kFar]);
    DrawInstanced(body(ped_mesh), g.ped_first, g.ped_count);
    DrawInstanced(lamp_mesh, g.lamp_first, g.lamp_count);
    gl.glEnable(GL_BLEND);
    gl.glDepthMask(GL_FALSE);
    DrawInstanced(shadow(car_mesh), g.veh_first[kNearCar], g.veh_count[kNearCar]);
    DrawInstanced(shadow(box_mesh), g.veh_first[kNearBox], g.veh_count[kNearBox]);
    DrawInstanced(shadow(far_mesh), g.veh_first[kFar], g.veh_count[kFar]);
    DrawInstanced(shadow(ped_mesh), g.ped_first, g.ped_count);
    gl.glDepthMask(GL_TRUE);
    gl.glDisable(GL_BLEND);
    Lap(timer, &prof.camera_surfaces_s);
  }

  // the background: a screen grid whose rows meet at the horizon (the camera never
  // rolls), sky colours above it, hazed grass below; each vertex's colour is computed
  // here along its view ray, and the pass only paints pixels nothing else covered
  void DrawBackground(const CameraView& v, const Condition& cond) {
    const Gl& gl = ctx.gl();
    const CameraConfig& cam = *v.cam;
    const double *F = v.F, *R = v.R, *U = v.U;
    const double tan_x = v.tan_x, tan_y = v.tan_y, aspect = v.aspect;
    const float* sun = v.sun;
    constexpr int kGx = 8, kGy = 5;
    const auto ray = [&](double nx, double ny, double d[3]) {
      double len = 0;
      for (int k = 0; k < 3; ++k) {
        d[k] = F[k] + nx * tan_x * R[k] - ny * tan_y * U[k];  // NDC y runs down the picture (the flip)
        len += d[k] * d[k];
      }
      len = std::sqrt(len);
      for (int k = 0; k < 3; ++k) d[k] /= len;
    };
    double horizon = 2.0;  // NDC y of the horizon; > 1: below the picture
    if (std::abs(U[2]) > 1e-6) horizon = std::clamp(F[2] / (tan_y * U[2]), -2.0, 2.0);
    // the grass, lit as a surface facing up, then hazed by its distance along the ray
    const float wet_dark = static_cast<float>(1.0 - 0.25 * cond.wetness);
    const Rgb grass{(82.0f / 255) * wet_dark * (cond.ambient.r + cond.sun_color.r * sun[2]),
                    (104.0f / 255) * wet_dark * (cond.ambient.g + cond.sun_color.g * sun[2]),
                    (60.0f / 255) * wet_dark * (cond.ambient.b + cond.sun_color.b * sun[2])};
    const auto ground_colour = [&](const double d[3]) {
      const double dist = d[2] < -1e-6 ? cam.z_m / -d[2] : 1e9;
      const double t = std::clamp((dist - kFadeStart_m) / (kFadeEnd_m - kFadeStart_m), 0.0, 1.0);
      const double fog = std::max(1.0 - std::exp(-cond.fog_density_per_m * dist), t * t * (3 - 2 * t));
      const double e = cond.exposure;
      return Rgb{static_cast<float>((grass.r + fog * (cond.fog_color.r - grass.r)) * e),
                 static_cast<float>((grass.g + fog * (cond.fog_color.g - grass.g)) * e),
                 static_cast<float>((grass.b + fog * (cond.fog_color.b - grass.b)) * e)};
    };
    sky.clear();
    const auto band = [&](double y0, double y1, bool is_sky) {
      if (y1 <= y0) return;
      SkyVertex grid[(kGx + 1) * (kGy + 1)];
      for (int j = 0; j <= kGy; ++j) {
        // ground rows crowd towards the horizon, where the haze changes fastest
        const double u = static_cast<double>(j) / kGy;
        const double ny = is_sky ? y0 + (y1 - y0) * u : y0 + (y1 - y0) * u * u;
        for (int i = 0; i <= kGx; ++i) {
          const double nx = -1.0 + 2.0 * i / kGx;
          double d[3];
          ray(nx, is_sky ? std::min(ny, horizon - 1e-4) : std::max(ny, horizon + 1e-4), d);
          const Rgb c = is_sky ? SkyColour(cond, d, sun) : ground_colour(d);
          grid[j * (kGx + 1) + i] = {static_cast<float>(nx), static_cast<float>(ny), c.r, c.g, c.b};
        }
      }
      for (int j = 0; j < kGy; ++j) {
        for (int i = 0; i < kGx; ++i) {
          const int a = j * (kGx + 1) + i, b = a + 1, c = a + kGx + 1, d = c + 1;
          for (int k : {a, b, d, a, d, c}) sky.push_back(grid[k]);
        }
      }
    };
    band(-1.0, std::min(horizon, 1.0), true);
    band(std::max(horizon, -1.0), 1.0, false);
    SunDisc(v, cond, aspect);
    gl.glUseProgram(sky_prog.id());
    gl.glBindVertexArray(sky_vao);
    gl.glBindBuffer(GL_ARRAY_BUFFER, sky_vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sky.size() * sizeof(SkyVertex)), sky.data(),
                    GL_STREAM_DRAW);
    gl.glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(sky.size()));
  }

  // the sun's disc, 0.6 deg across, if it is in view: a fan appended to the sky's triangles
  void SunDisc(const CameraView& v, const Condition& cond, double aspect) {
    const double *F = v.F, *R = v.R, *U = v.U;
    const double tan_x = v.tan_x, tan_y = v.tan_y;
    const float* sun = v.sun;
    const double sr = sun[0] * R[0] + sun[1] * R[1] + sun[2] * R[2];
    const double su = sun[0] * U[0] + sun[1] * U[1] + sun[2] * U[2];
    const double sf = sun[0] * F[0] + sun[1] * F[1] + sun[2] * F[2];
    if (!(cond.sun_disc && sf > 0.05)) return;
    const double cx = sr / sf / tan_x, cy = -su / sf / tan_y;
    const double rx = std::tan(0.3 * kPi / 180.0) / tan_x * 1.6, ry = rx * aspect;
    const float k = static_cast<float>(4.0 * cond.exposure);
    const SkyVertex centre{static_cast<float>(cx), static_cast<float>(cy), cond.sun_color.r * k,
                           cond.sun_color.g * k, cond.sun_color.b * k};
    for (int i = 0; i < 10; ++i) {
      const double a0 = 2 * kPi * i / 10, a1 = 2 * kPi * (i + 1) / 10;
      SkyVertex p0 = centre, p1 = centre;
      p0.x = static_cast<float>(cx + rx * std::cos(a0));
      p0.y = static_cast<float>(cy + ry * std::sin(a0));
      p1.x = static_cast<float>(cx + rx * std::cos(a1));
      p1.y = static_cast<float>(cy + ry * std::sin(a1));
      sky.insert(sky.end(), {centre, p0, p1});
    }
  }

  // rain: streaks over everything
  void DrawRain(const sim::WorldState& state, const Condition& cond) {
    if (cond.rain <= 0.0) return;
    const Gl& gl = ctx.gl();
    gl.glDisable(GL_DEPTH_TEST);
    gl.glEnable(GL_BLEND);
    gl.glUseProgram(rain_prog.id());
    gl.glUniform1f(rain_prog["u_time"], static_cast<float>(std::fmod(state.time_s, 100.0)));
    const float tint = cond.night ? 0.25f : 0.82f;
    gl.glUniform3f(rain_prog["u_tint"], tint, tint, tint * 1.04f);
    gl.glDrawArrays(GL_TRIANGLES, 0, 6 * static_cast<int>(110 * cond.rain));  // streaks
  }
};

Renderer::Renderer(const sim::WorldModel& model, const RenderConfig& config) {
  // llvmpipe reads LP_NUM_THREADS when the process's first context is made
  if (config.lp_threads >= 0) setenv("LP_NUM_THREADS", std::to_string(config.lp_threads).c_str(), 0);
  impl_ = std::make_unique<Impl>(model, config);
}

Renderer::~Renderer() = default;

void Renderer::SetCondition(const std::string& name) { impl_->condition = &FindCondition(name); }
const Condition& Renderer::condition() const { return *impl_->condition; }
const RenderConfig& Renderer::config() const { return impl_->config; }

void Renderer::RenderBev(const sim::WorldState& state, BevImage* out) { impl_->RenderBev(state, out); }

void Renderer::RenderCamera(const sim::WorldState& state, size_t index, Image* out) {
  impl_->RenderCamera(state, index, out);
}

void Renderer::RenderCameras(const sim::WorldState& state, std::vector<Image>* out) {
  out->resize(impl_->config.cameras.size());
  for (size_t i = 0; i < out->size(); ++i) impl_->RenderCamera(state, i, &(*out)[i]);
}

const RenderProfile& Renderer::profile() const { return impl_->prof; }

Renderer::SceneStats Renderer::stats() const {
  SceneStats s;
  s.bev_triangles = impl_->scene.bev_vertices.size() / 3;
  s.camera_triangles = impl_->scene.mesh.size() / 3;
  s.buildings = static_cast<size_t>(impl_->scene.buildings);
  s.light_heads = impl_->scene.heads.size();
  s.light_bars = impl_->scene.bars.size();
  return s;
}

}  // namespace roadschool::render
