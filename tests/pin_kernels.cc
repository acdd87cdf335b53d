// Linked into every test program: the tests run the math kernels that roadschool runs
// (core/kernels.h), whether started by ctest or by hand. PinKernels may restart the program.

#include "roadschool/core/kernels.h"

namespace {
const bool kPinned = [] {
  roadschool::PinKernels();
  return true;
}();
}  // namespace
