// The run-log reader on crafted files: every length read from a file is bounded by what the file
// holds, so a corrupt length is a one-line InputError naming the file, never a huge allocation.

#include "roadschool/eval/runlog.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace roadschool::eval {
namespace {

using roadschool::testing::ScratchDir;

const std::string kHeader =
    R"({"suite_file":"scenarios/smoke.yaml","route":"grid_left","repetition":0,"seed":1,"agent":"idle",)"
    R"("map":"grid","condition":"clear_noon","dt_s":0.05,"vehicle_length_m":4.5,"vehicle_width_m":1.9,)"
    R"("route_length_m":300.0,"light_ids":["A1"]})";

template <typename T>
void Put(std::string* b, T v) {
  b->append(reinterpret_cast<const char*>(&v), sizeof v);
}

// the file's start: magic and a header of `header_len` bytes claimed (the real header's if -1)
std::string Start(int64_t header_len = -1, const std::string& header = kHeader) {
  std::string b("RSLOG2\n\0", 8);
  Put<uint32_t>(&b, header_len < 0 ? static_cast<uint32_t>(header.size()) : static_cast<uint32_t>(header_len));
  b += header;
  return b;
}

// one step's body: step, time, ten floats, then the counts and items the test gives
std::string StepBody(uint32_t fresh, const std::string& fresh_items, uint32_t actors, const std::string& actor_items,
                     float ego_x = 1.0f) {
  std::string s;
  Put<int64_t>(&s, 0);
  Put<double>(&s, 0.05);
  Put<float>(&s, ego_x);
  for (int i = 0; i < 9; ++i) Put<float>(&s, 0.0f);
  Put<uint32_t>(&s, fresh);
  s += fresh_items;
  Put<uint32_t>(&s, actors);
  s += actor_items;
  Put<uint16_t>(&s, 0);  // lights
  Put<uint16_t>(&s, 0);  // events
  return s;
}

std::string Framed(const std::string& body) {
  std::string b;
  Put<uint32_t>(&b, static_cast<uint32_t>(body.size()));
  return b + body;
}

// reads the whole log; returns the InputError's text, "" if it read cleanly
std::string ReadError(const std::string& path, int* steps = nullptr) {
  try {
    RunLogReader log(path);
    RunLogStep step;
    int n = 0;
    while (log.Next(&step)) ++n;
    if (steps) *steps = n;
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string WriteFile(const ScratchDir& dir, const std::string& name, const std::string& bytes) {
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(RunLogReader, ReadsAWellFormedCraftedLog) {
  const ScratchDir dir("runlog_good");
  std::string fresh;
  Put<int32_t>(&fresh, 7);
  Put<uint8_t>(&fresh, 1);  // a pedestrian
  Put<float>(&fresh, 0.5f);
  Put<float>(&fresh, 0.5f);
  std::string actor;
  Put<int32_t>(&actor, 7);
  Put<float>(&actor, 3.0f);
  Put<float>(&actor, 4.0f);
  Put<int16_t>(&actor, 15708);  // 1.5708 rad
  Put<uint16_t>(&actor, 150);   // 1.5 m/s
  const std::string path = WriteFile(dir, "good.rslog", Start() + Framed(StepBody(1, fresh, 1, actor)) +
                                                            Framed(StepBody(0, "", 1, actor)));
  RunLogReader log(path);
  EXPECT_EQ(log.header().route, "grid_left");
  RunLogStep step;
  ASSERT_TRUE(log.Next(&step));
  ASSERT_TRUE(log.Next(&step));
  ASSERT_EQ(step.actors.size(), 1u);
  EXPECT_EQ(step.actors[0].kind, ActorKind::kPedestrian);
  EXPECT_DOUBLE_EQ(step.actors[0].pose.x, 3.0);
  EXPECT_NEAR(step.actors[0].pose.yaw_rad, 1.5708, 1e-9);
  EXPECT_DOUBLE_EQ(step.actors[0].speed_mps, 1.5);
  EXPECT_FALSE(log.Next(&step));
}

struct Crafted {
  const char* name;
  std::string bytes;
  const char* mention;
};

// each is refused with one line naming the file; none allocates by the length it claims
// (before the fix, 0xFFFFFFF0 allocated 4.3 GB and 0xFFFFFFFF threw std::bad_alloc)
TEST(RunLogReader, BoundsEveryLengthByTheFileSize) {
  const ScratchDir dir("runlog_bad");
  std::string huge_handle;
  Put<int32_t>(&huge_handle, 0x7FFFFFFF);
  Put<uint8_t>(&huge_handle, 0);
  Put<float>(&huge_handle, 4.0f);
  Put<float>(&huge_handle, 2.0f);
  std::string unknown_kind;
  Put<int32_t>(&unknown_kind, 1);
  Put<uint8_t>(&unknown_kind, 9);
  Put<float>(&unknown_kind, 4.0f);
  Put<float>(&unknown_kind, 2.0f);
  std::string step_len;
  Put<uint32_t>(&step_len, 0xFFFFFFF0u);
  const std::vector<Crafted> cases = {
      {"header_fffffff0", Start(0xFFFFFFF0ll, ""), "truncated or corrupt"},
      {"header_ffffffff", Start(0xFFFFFFFFll, ""), "truncated or corrupt"},
      {"header_one_more", Start(static_cast<int64_t>(kHeader.size()) + 1), "truncated or corrupt"},
      {"header_not_json", Start(-1, "{\"route\": "), "bad run log header"},
      {"header_negative_seed", Start(-1, std::string(kHeader).replace(kHeader.find("\"seed\":1"), 8, "\"seed\":-1")),
       "seed"},
      {"step_fffffff0", Start() + step_len, "truncated or corrupt"},
      {"step_cut", Start() + Framed(StepBody(0, "", 0, "")).substr(0, 20), "truncated or corrupt"},
      {"fresh_count_huge", Start() + Framed(StepBody(0xFFFFFFFFu, "", 0, "")), "counts more"},
      {"actor_count_huge", Start() + Framed(StepBody(0, "", 0xFFFFFFFFu, "")), "counts more"},
      {"actor_unknown", Start() + Framed(StepBody(0, "", 1, std::string(16, '\0'))), "never given"},
      {"actor_kind_unknown", Start() + Framed(StepBody(1, unknown_kind, 0, "")), "unknown kind"},
      {"ego_nan", Start() + Framed(StepBody(0, "", 0, "", std::nanf(""))), "finite"},
      {"stray_bytes", Start() + Framed(StepBody(0, "", 0, "")) + "xy", "truncated or corrupt"},
      {"not_a_log", std::string("RSLOG1\n\0", 8), "not a roadschool run log"},
  };
  for (const Crafted& c : cases) {
    const std::string path = WriteFile(dir, std::string(c.name) + ".rslog", c.bytes);
    const std::string err = ReadError(path);
    ASSERT_FALSE(err.empty()) << c.name << " was read as a log";
    EXPECT_NE(err.find(path), std::string::npos) << c.name << ": " << err;
    EXPECT_NE(err.find(c.mention), std::string::npos) << c.name << ": " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << c.name << ": one line: " << err;
  }
  // a handle is not a size: 0x7FFFFFFF reads with no 51 GB footprint table (it was a vector by handle)
  int steps = 0;
  EXPECT_EQ(ReadError(WriteFile(dir, "huge_handle.rslog", Start() + Framed(StepBody(1, huge_handle, 0, ""))), &steps),
            "");
  EXPECT_EQ(steps, 1);
}

}  // namespace
}  // namespace roadschool::eval
