#pragma once
// Built-in agents for tests and baselines: `idle` (holds the brake) and
// `scripted:...` (a fixed control sequence). Both run on the sensors track
// and need no sensors.

#include <memory>
#include <string>
#include <vector>

#include "roadschool/agents/agent.h"

namespace roadschool::agents {

/// Holds the brake: the ego never moves.
class IdleAgent : public Agent {
 public:
  Track track() const override { return Track::kSensors; }
  SensorSpec sensors() const override { return {}; }
  vehicle::Controls RunStep(const Observation&, double) override { return {0.0, 0.0, 1.0}; }
};

/// Plays a fixed sequence of controls, each held for a duration; after the
/// last it holds the brake.
class ScriptedAgent : public Agent {
 public:
  struct Segment {
    vehicle::Controls controls;
    double duration_s = 0.0;  // [s]
  };
  explicit ScriptedAgent(std::vector<Segment> segments) : segments_(std::move(segments)) {}
  /// Parses "STEER,THROTTLE,BRAKE@SECONDS;..." e.g. "0,0.6,0@8;0,0,1@2".
  /// Throws InputError naming the bad part.
  static std::vector<Segment> Parse(const std::string& text);

  Track track() const override { return Track::kSensors; }
  SensorSpec sensors() const override { return {}; }
  /// The controls for the step that ends at `time_s` (it starts one dt earlier).
  vehicle::Controls RunStep(const Observation& obs, double time_s) override;

 private:
  std::vector<Segment> segments_;
};

/// The privileged teacher (planner::Teacher) as an agent.
class TeacherAgent : public Agent {
 public:
  TeacherAgent();
  ~TeacherAgent() override;
  Track track() const override { return Track::kPrivileged; }
  SensorSpec sensors() const override { return {true, false, 0}; }
  vehicle::Controls RunStep(const Observation& obs, double time_s) override;
  /// The last plan's reason (name and planner::Reason value) and waypoints (labels for students, HUD).
  const char* reason() const;
  int reason_code() const;
  const std::vector<Vec2>& waypoints() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The teacher's plan driven as a student drives its predicted waypoints: the teacher plans, and
/// the students' controller (planner::WaypointFollower, at most the lane's speed limit) turns its
/// waypoints into controls. A privileged diagnostic: what a student that predicted the teacher's
/// waypoints without error would score, so what the controller alone costs.
class TeacherPlanAgent : public TeacherAgent {
 public:
  vehicle::Controls RunStep(const Observation& obs, double time_s) override;
};

}  // namespace roadschool::agents
