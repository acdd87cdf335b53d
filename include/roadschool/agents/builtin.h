#pragma once
// Built-in drivers for tests and baselines: `idle` (holds the brake) and
// `scripted:...` (a fixed control sequence).

#include <memory>
#include <string>
#include <vector>

#include "roadschool/sim/world.h"

namespace roadschool::agents {

/// Holds the brake: the ego never moves.
class IdleDriver : public sim::Driver {
 public:
  vehicle::Controls Act(const sim::WorldModel&, const sim::WorldState&) override {
    return {0.0, 0.0, 1.0};
  }
};

/// Plays a fixed sequence of controls, each held for a duration; after the
/// last it holds the brake.
class ScriptedDriver : public sim::Driver {
 public:
  struct Segment {
    vehicle::Controls controls;
    double duration_s = 0.0;  // [s]
  };
  explicit ScriptedDriver(std::vector<Segment> segments) : segments_(std::move(segments)) {}
  /// Parses "STEER,THROTTLE,BRAKE@SECONDS;..." e.g. "0,0.6,0@8;0,0,1@2".
  /// Throws InputError naming the bad part.
  static std::vector<Segment> Parse(const std::string& text);
  vehicle::Controls Act(const sim::WorldModel& model, const sim::WorldState& state) override;

 private:
  std::vector<Segment> segments_;
};

/// Makes a driver from an agent name: "idle" or "scripted:SEQUENCE".
/// Throws InputError for an unknown name.
std::unique_ptr<sim::Driver> MakeDriver(const std::string& agent);

}  // namespace roadschool::agents
