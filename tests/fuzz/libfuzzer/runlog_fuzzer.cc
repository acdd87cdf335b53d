// libFuzzer target: the run-log reader (eval::RunLogReader), header and every step.
#include "fuzz_input.h"
#include "roadschool/eval/runlog.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    roadschool::eval::RunLogReader log(roadschool::fuzz::WriteInput(data, size, ".rslog"));
    roadschool::eval::RunLogStep step;
    while (log.Next(&step)) {
    }
  } catch (const roadschool::InputError&) {
  }
  return 0;
}
