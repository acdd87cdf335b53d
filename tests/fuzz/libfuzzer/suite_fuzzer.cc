// libFuzzer target: the suite loader (io::LoadSuite).
#include "fuzz_input.h"
#include "roadschool/io/suite.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    roadschool::io::LoadSuite(roadschool::fuzz::WriteInput(data, size, ".yaml"));
  } catch (const roadschool::InputError&) {
  }
  return 0;
}
