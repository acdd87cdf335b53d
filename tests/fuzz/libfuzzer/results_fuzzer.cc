// libFuzzer target: the results reader (eval::ReadResults); what it reads is written and read again.
#include "fuzz_input.h"
#include "roadschool/eval/results.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::string path = roadschool::fuzz::WriteInput(data, size, ".json");
    const roadschool::eval::Results r = roadschool::eval::ReadResults(path);
    roadschool::eval::Summarize(r);
    roadschool::eval::WriteResults(path + ".again", r);
    roadschool::eval::ReadResults(path + ".again");
  } catch (const roadschool::InputError&) {
  }
  return 0;
}
