#include "roadschool/vehicle/physics.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace roadschool::vehicle {
namespace {

constexpr double kGravity_mps2 = 9.81;
constexpr double kAirDensity_kgpm3 = 1.225;
constexpr uintptr_t kEgoTag = 0;
constexpr uintptr_t kActorTagOffset = uintptr_t{1} << 32;  // tag = handle + offset
constexpr double kStopSpeed_mps = 0.05;  // below this a braking car is held still

b2Vec2 B(Vec2 v) { return {static_cast<float>(v.x), static_cast<float>(v.y)}; }

}  // namespace

struct PhysicsWorld::Impl : public b2ContactListener {
  VehicleParams p;
  b2World world{b2Vec2(0.0f, 0.0f)};  // top-down: no gravity
  b2Body* ego = nullptr;

  struct ActorBody {
    b2Body* body = nullptr;
    ActorKind kind = ActorKind::kVehicle;
    double length_m = 0, width_m = 0;
    double speed_mps = 0;
    double z_m = 0;    // elevation: one on a bridge does not meet the ego under it
    int touching = 0;  // fixtures of the ego touching this actor now
    uint64_t stamp = 0;
  };
  std::unordered_map<ActorHandle, ActorBody> statics;  // static obstacles, by negative handle
  std::vector<ActorBody> by_handle;                    // mirrored actors, indexed by handle
  std::vector<ActorHandle> alive;                      // handles with a body
  uint64_t stamp = 0;
  int static_count = 0;
  std::vector<Contact>* new_contacts = nullptr;
  double ego_z_m = 0;

  static ActorHandle HandleOf(uintptr_t tag) {
    return static_cast<ActorHandle>(tag) - static_cast<ActorHandle>(kActorTagOffset);
  }

  // the actor handle of the non-ego fixture of an ego contact, if it is one
  bool EgoContact(b2Contact* c, ActorHandle* handle) const {
    const uintptr_t a = c->GetFixtureA()->GetUserData().pointer;
    const uintptr_t b = c->GetFixtureB()->GetUserData().pointer;
    if (a == kEgoTag && b != kEgoTag) {
      *handle = HandleOf(b);
      return true;
    }
    if (b == kEgoTag && a != kEgoTag) {
      *handle = HandleOf(a);
      return true;
    }
    return false;
  }

  ActorBody* Find(ActorHandle h) {
    if (h < 0) {
      auto it = statics.find(h);
      return it == statics.end() ? nullptr : &it->second;
    }
    return h < static_cast<ActorHandle>(by_handle.size()) && by_handle[h].body ? &by_handle[h] : nullptr;
  }

  void BeginContact(b2Contact* c) override {
    ActorHandle h;
    if (!EgoContact(c, &h)) return;
    ActorBody* a = Find(h);
    if (!a) return;
    if (a->touching++ == 0 && new_contacts && std::abs(a->z_m - ego_z_m) <= kLevelSeparation_m) {
      const b2Vec2 pos = ego->GetPosition();
      new_contacts->push_back({h, a->kind, {pos.x, pos.y},
                               b2Dot(ego->GetLinearVelocity(), ego->GetWorldVector({1, 0})), a->speed_mps});
    }
  }
  void EndContact(b2Contact* c) override {
    ActorHandle h;
    if (!EgoContact(c, &h)) return;
    ActorBody* a = Find(h);
    if (a && a->touching > 0) --a->touching;
  }

  b2Body* MakeActorBody(ActorHandle h, ActorKind kind, double length_m, double width_m) {
    b2BodyDef def;
    def.type = kind == ActorKind::kStatic ? b2_staticBody : b2_kinematicBody;
    b2Body* body = world.CreateBody(&def);
    b2PolygonShape box;
    b2CircleShape circle;
    b2FixtureDef fd;
    if (kind == ActorKind::kPedestrian) {
      circle.m_radius = static_cast<float>(0.5 * std::max(length_m, width_m));
      fd.shape = &circle;
    } else {
      box.SetAsBox(static_cast<float>(0.5 * length_m), static_cast<float>(0.5 * width_m));
      fd.shape = &box;
    }
    fd.isSensor = true;  // one event per contact, no bouncing off mirrored actors
    fd.userData.pointer = static_cast<uintptr_t>(h) + kActorTagOffset;
    body->CreateFixture(&fd);
    return body;
  }
};

PhysicsWorld::PhysicsWorld(const VehicleParams& params, const Pose2& start, double start_speed_mps)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.p = params;
  m.world.SetContactListener(&m);

  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position = B(start.Position());
  def.angle = static_cast<float>(start.yaw_rad);
  def.linearVelocity = B(start_speed_mps * start.Heading());
  def.allowSleep = false;
  def.bullet = true;
  m.ego = m.world.CreateBody(&def);
  b2PolygonShape box;
  box.SetAsBox(static_cast<float>(0.5 * params.length_m), static_cast<float>(0.5 * params.width_m));
  b2FixtureDef fd;
  fd.shape = &box;
  fd.density = 1.0f;
  fd.friction = 0.0f;
  fd.userData.pointer = kEgoTag;
  m.ego->CreateFixture(&fd);
  // mass and yaw inertia of the car, centre of mass between the axles
  b2MassData mass;
  mass.mass = static_cast<float>(params.mass_kg);
  const double rear_axle_x = -0.5 * params.wheelbase_m;
  mass.center = {static_cast<float>(rear_axle_x + params.wheelbase_m - params.cg_to_front_axle_m), 0.0f};
  const double l = params.length_m, w = params.width_m;
  mass.I = static_cast<float>(params.mass_kg * (l * l + w * w) / 12.0 +
                              params.mass_kg * mass.center.x * mass.center.x);
  m.ego->SetMassData(&mass);

  ego_.pose = start;
  ego_.speed_mps = start_speed_mps;
}

PhysicsWorld::~PhysicsWorld() = default;

void PhysicsWorld::SetEgoElevation(double z_m) { impl_->ego_z_m = z_m; }

void PhysicsWorld::MirrorActors(const std::vector<Actor>& actors) {
  Impl& m = *impl_;
  ++m.stamp;
  for (const Actor& a : actors) {
    if (a.handle >= static_cast<ActorHandle>(m.by_handle.size())) m.by_handle.resize(a.handle + 1);
    Impl::ActorBody& ab = m.by_handle[a.handle];
    const b2Vec2 position = B(a.pose.Position());
    const float angle = static_cast<float>(a.pose.yaw_rad);
    if (!ab.body) {
      ab.kind = a.kind;
      ab.length_m = a.length_m;
      ab.width_m = a.width_m;
      ab.body = m.MakeActorBody(a.handle, a.kind, a.length_m, a.width_m);
      m.alive.push_back(a.handle);
      ab.body->SetTransform(position, angle);
    } else if (ab.body->GetPosition() != position || ab.body->GetAngle() != angle) {
      // kinematic bodies keep zero velocity: we give the pose, Step moves nothing
      ab.body->SetTransform(position, angle);
    }
    ab.speed_mps = a.speed_mps;
    ab.z_m = a.z_m;
    ab.stamp = m.stamp;
  }
  // actors that left SUMO leave the world
  for (size_t i = 0; i < m.alive.size();) {
    Impl::ActorBody& ab = m.by_handle[m.alive[i]];
    if (ab.stamp != m.stamp) {
      m.world.DestroyBody(ab.body);
      ab = Impl::ActorBody{};
      m.alive[i] = m.alive.back();
      m.alive.pop_back();
    } else {
      ++i;
    }
  }
}

void PhysicsWorld::AddStaticObstacle(const std::vector<Vec2>& polygon) {
  Impl& m = *impl_;
  const ActorHandle h = -1 - m.static_count++;
  Impl::ActorBody ab;
  ab.kind = ActorKind::kStatic;
  b2BodyDef def;
  def.type = b2_staticBody;
  ab.body = m.world.CreateBody(&def);
  // a convex polygon of up to 8 vertices is one solid shape; any other simple
  // polygon becomes its outline (a chain loop), touched when crossing an edge
  std::vector<b2Vec2> pts;
  for (Vec2 v : polygon) pts.push_back(B(v));
  b2PolygonShape solid;
  b2ChainShape chain;
  b2FixtureDef fd;
  bool convex = pts.size() >= 3 && pts.size() <= b2_maxPolygonVertices;
  for (size_t i = 0; convex && i < pts.size(); ++i) {
    const b2Vec2 a = pts[i], b = pts[(i + 1) % pts.size()], c = pts[(i + 2) % pts.size()];
    convex = b2Cross(b - a, c - b) > 0.0f;  // counter-clockwise turns only
  }
  if (convex) {
    solid.Set(pts.data(), static_cast<int32>(pts.size()));
    fd.shape = &solid;
  } else {
    chain.CreateLoop(pts.data(), static_cast<int32>(pts.size()));
    fd.shape = &chain;
  }
  fd.isSensor = true;
  fd.userData.pointer = static_cast<uintptr_t>(h) + kActorTagOffset;
  ab.body->CreateFixture(&fd);
  m.statics.emplace(h, ab);
}

void PhysicsWorld::Step(const Controls& controls, double dt_s) {
  Impl& m = *impl_;
  const VehicleParams& p = m.p;
  new_contacts_.clear();
  m.new_contacts = &new_contacts_;

  const double steer_cmd = std::clamp(controls.steer, -1.0, 1.0) * p.max_steer_rad;
  const double throttle = std::clamp(controls.throttle, 0.0, 1.0);
  const double brake = std::clamp(controls.brake, 0.0, 1.0);
  const double speed_before = ego_.speed_mps;
  const double h = dt_s / p.substeps;
  b2Body* body = m.ego;
  const double b_cg_to_rear = p.wheelbase_m - p.cg_to_front_axle_m;
  const double load_front_n = p.mass_kg * kGravity_mps2 * b_cg_to_rear / p.wheelbase_m;
  const double load_rear_n = p.mass_kg * kGravity_mps2 * p.cg_to_front_axle_m / p.wheelbase_m;
  const double inv_mass = 1.0 / p.mass_kg;
  const double inv_inertia = 1.0 / body->GetInertia();

  for (int k = 0; k < p.substeps; ++k) {
    // steering: the road-wheel angle follows the command at a bounded rate
    const double max_delta = p.max_steer_rate_radps * h;
    ego_.steer_rad += std::clamp(steer_cmd - ego_.steer_rad, -max_delta, max_delta);

    const b2Vec2 forward = body->GetWorldVector({1.0f, 0.0f});
    const b2Vec2 velocity = body->GetLinearVelocity();
    const double v_long = b2Dot(velocity, forward);
    const double speed = std::abs(v_long);

    // longitudinal: rear-wheel drive limited by force, power and grip; brakes; drag; rolling
    double drive = throttle * std::min(p.max_drive_force_n, p.max_power_w / std::max(speed, 1.0));
    if (v_long > p.max_speed_mps) drive = 0.0;
    drive = std::min(drive, p.tyre_friction * load_rear_n);
    double resist = brake * p.mass_kg * p.max_brake_decel_mps2 +
                    0.5 * kAirDensity_kgpm3 * p.drag_coefficient * p.frontal_area_m2 * v_long * v_long;
    if (speed > kStopSpeed_mps) resist += p.rolling_resistance * p.mass_kg * kGravity_mps2;
    // resistance opposes motion and never reverses it
    const double sign = v_long >= 0.0 ? 1.0 : -1.0;
    double dv = (drive - sign * resist) * inv_mass * h;
    if (sign * (v_long + dv) < 0.0 && std::abs(drive) < sign * resist) dv = -v_long;
    body->ApplyLinearImpulseToCenter(
        {static_cast<float>(forward.x * dv * p.mass_kg), static_cast<float>(forward.y * dv * p.mass_kg)},
        true);

    // lateral tyre forces at each axle: linear in slip angle, saturated by
    // friction, and never more than what stops the axle's sideways slide this
    // substep (which keeps the model stable at any speed). The two axles'
    // impulses are solved together, as they both turn the body.
    const double rear_axle_x = -0.5 * p.wheelbase_m;
    const double front_axle_x = rear_axle_x + p.wheelbase_m;
    const double drive_used = std::min(std::abs(drive - sign * resist), p.tyre_friction * load_rear_n);
    const double axle_x[2] = {front_axle_x, rear_axle_x};
    const double axle_angle[2] = {ego_.steer_rad, 0.0};
    const double grip[2] = {
        p.tyre_friction * load_front_n,
        std::sqrt(std::max(0.0, std::pow(p.tyre_friction * load_rear_n, 2) - drive_used * drive_used))};
    b2Vec2 point[2], normal[2];
    double v_lat[2], budget[2], rn[2];
    for (int i = 0; i < 2; ++i) {
      point[i] = body->GetWorldPoint({static_cast<float>(axle_x[i]), 0.0f});
      const float c = static_cast<float>(std::cos(axle_angle[i]));
      const float s = static_cast<float>(std::sin(axle_angle[i]));
      normal[i] = body->GetWorldVector({-s, c});
      const b2Vec2 v = body->GetLinearVelocityFromWorldPoint(point[i]);
      v_lat[i] = b2Dot(v, normal[i]);
      const double v_fwd = b2Dot(v, body->GetWorldVector({c, s}));
      const double slip = std::atan2(std::abs(v_lat[i]), std::max(std::abs(v_fwd), 0.5));
      budget[i] = std::min(p.cornering_stiffness_npr * slip, grip[i]) * h;
      rn[i] = b2Cross(point[i] - body->GetWorldCenter(), normal[i]);
    }
    // impulses j that zero both axles' lateral velocities: A j = -v_lat
    double a[2][2];
    for (int i = 0; i < 2; ++i) {
      for (int k = 0; k < 2; ++k) a[i][k] = b2Dot(normal[i], normal[k]) * inv_mass + rn[i] * rn[k] * inv_inertia;
    }
    const double det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    double j[2] = {0.0, 0.0};
    if (std::abs(det) > 1e-12) {
      j[0] = (-v_lat[0] * a[1][1] + v_lat[1] * a[0][1]) / det;
      j[1] = (-v_lat[1] * a[0][0] + v_lat[0] * a[1][0]) / det;
    }
    // each axle gives at most its tyre budget; the other then does what it can
    for (int i = 0; i < 2; ++i) {
      if (std::abs(j[i]) > budget[i]) {
        j[i] = std::copysign(budget[i], j[i]);
        const int o = 1 - i;
        j[o] = std::clamp(-(v_lat[o] + a[o][i] * j[i]) / a[o][o], -budget[o], budget[o]);
      }
    }
    for (int i = 0; i < 2; ++i) {
      body->ApplyLinearImpulse({static_cast<float>(normal[i].x * j[i]), static_cast<float>(normal[i].y * j[i])},
                               point[i], true);
    }
    // a braked car at a standstill is held by its brakes
    if (brake > 0.0 && std::abs(b2Dot(body->GetLinearVelocity(), forward)) < kStopSpeed_mps && drive <= 0.0) {
      body->SetLinearVelocity({0.0f, 0.0f});
      body->SetAngularVelocity(0.0f);
    }
    m.world.Step(static_cast<float>(h), 8, 3);
  }
  m.new_contacts = nullptr;

  const b2Vec2 pos = body->GetPosition();
  const b2Vec2 vel = body->GetLinearVelocity();
  const b2Vec2 fwd = body->GetWorldVector({1.0f, 0.0f});
  const b2Vec2 left = body->GetWorldVector({0.0f, 1.0f});
  ego_.pose = {pos.x, pos.y, WrapAngle(body->GetAngle())};
  ego_.speed_mps = b2Dot(vel, fwd);
  ego_.lateral_mps = b2Dot(vel, left);
  ego_.yaw_rate_radps = body->GetAngularVelocity();
  ego_.accel_mps2 = (ego_.speed_mps - speed_before) / dt_s;
}

int PhysicsWorld::actor_count() const {
  return static_cast<int>(impl_->alive.size() + impl_->statics.size());
}

}  // namespace roadschool::vehicle
