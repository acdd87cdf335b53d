// The core module is header-only but for this translation unit, which keeps
// it a real library target that the others link.
#include "roadschool/core/rng.h"
#include "roadschool/core/timer.h"
#include "roadschool/core/types.h"
