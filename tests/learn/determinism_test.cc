// The same model scores the same on any x86-64 machine: its outputs on fixed inputs are stored
// here to the last bit (core/kernels.h pins the math kernels; docs/determinism.md).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "roadschool/core/kernels.h"
#include "roadschool/learn/student.h"

namespace roadschool::learn {
namespace {

// a fixed picture: stripes and a gradient, different in every channel and frame
std::vector<uint8_t> Pattern(int width, int height, int frame) {
  std::vector<uint8_t> rgb(static_cast<size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < 3; ++c) {
        rgb[(static_cast<size_t>(y) * width + x) * 3 + c] =
            static_cast<uint8_t>((x * (7 + c) + y * (13 - 2 * c) + 29 * frame + ((x / 16 + y / 9) % 2) * 90) % 256);
      }
    }
  }
  return rgb;
}

uint64_t Bits(double v) {
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// the shipped student's waypoints for a fixed input, with one torch thread (as in evaluation)
std::vector<double> ShippedStudentOutputs() {
  SetThreads(1);
  const std::unique_ptr<Policy> p = LoadStudent(std::string(ROADSCHOOL_SOURCE_DIR) + "/models/student.pt");
  const StudentConfig& c = p->config();
  std::vector<std::vector<uint8_t>> frames;
  StudentInput in;
  for (int f = 0; f < c.frames(); ++f) frames.push_back(Pattern(c.width, c.height, f));
  for (const auto& f : frames) in.frames.push_back(f.data());
  const std::vector<uint8_t> tele = Pattern(kTeleWidth, kTeleHeight, 7);
  if (c.tele) in.tele = tele.data();
  in.speed_mps = 6.25f;
  in.command = 3;
  in.target_point[0] = 21.5f;
  in.target_point[1] = -2.25f;
  for (int i = 0; i < kRadarValues; ++i) in.radar[i] = i % 2 == 0 ? 10.0f + 2.5f * i : 0.5f * (i % 5);
  std::vector<double> out;
  for (const Vec2& w : p->Predict(in).waypoints) out.insert(out.end(), {w.x, w.y});
  return out;
}

TEST(Determinism, TestsRunThePinnedKernels) {
  EXPECT_TRUE(KernelsPinned()) << KernelsDescription();
  EXPECT_EQ(KernelsDescription(), "avx2 (pinned)");
}

// stored from a run on an AVX-512 machine with the pinned kernels; a machine with AVX2 only must
// give the same bits. If the shipped student is retrained, the failure prints the new values to
// store.
TEST(Determinism, TheShippedStudentGivesTheStoredBits) {
  const std::vector<uint64_t> stored = {
      0x4008e21bc0000000ull, 0xbfc52b2280000000ull, 0x4019d3b2e0000000ull, 0xbfd985e5c0000000ull,
      0x4023e61a80000000ull, 0xbfe61c7ac0000000ull, 0x402b5ab9c0000000ull, 0xbff0238160000000ull,
      0x40317c8e40000000ull, 0xbff50be720000000ull, 0x4035575980000000ull, 0xbffb5c7e80000000ull,
      0x40395af500000000ull, 0xc0002ba9e0000000ull, 0x403d65d300000000ull, 0xc0029d8d20000000ull,
  };
  const std::vector<double> got = ShippedStudentOutputs();
  std::string all;
  for (double v : got) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "0x%016llxull, ", static_cast<unsigned long long>(Bits(v)));
    all += buf;
  }
  ASSERT_EQ(got.size(), stored.size()) << "got: " << all;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(Bits(got[i]), stored[i]) << "value " << i << " = " << got[i] << "; all: " << all;
  }
}

}  // namespace
}  // namespace roadschool::learn
