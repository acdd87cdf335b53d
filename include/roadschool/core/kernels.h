#pragma once
// The math kernels a run uses. libtorch's oneDNN, ATen and OpenBLAS each choose their kernels by
// the CPU they find (AVX-512 against AVX2), the floats differ in the last bits, and a closed loop
// amplifies them: the same student scored 78.67 on smoke with AVX-512 kernels and 77.67 with
// AVX2 ones. roadschool pins every library to the AVX2 + FMA kernels (what every x86-64 CPU since
// Intel Haswell, 2013, and AMD Zen, 2017, runs), so a model scores the same on any such machine.
// docs/determinism.md has the measurements.

#include <string>
#include <vector>

namespace roadschool {

/// One environment setting that selects a library's kernels.
struct KernelSetting {
  const char* name;   // the library's environment variable
  const char* value;  // the pinned choice
};

/// The settings: OPENBLAS_CORETYPE=Haswell, ONEDNN_MAX_CPU_ISA=AVX2 (and its older name
/// DNNL_MAX_CPU_ISA), ATEN_CPU_CAPABILITY=avx2.
const std::vector<KernelSetting>& PinnedKernelSettings();

/// Setting this environment variable to 1 keeps each library's own choice (faster on some CPUs;
/// scores may then differ from other machines').
inline constexpr const char* kNativeKernelsVariable = "ROADSCHOOL_NATIVE_KERNELS";

/// True when every pinned setting is in this process's environment.
bool KernelsPinned();

/// "avx2 (pinned)" or "native (ROADSCHOOL_NATIVE_KERNELS=1)": what results and benchmarks record.
std::string KernelsDescription();

/// Makes this process run the pinned kernels. OpenBLAS reads its setting when it is loaded, before
/// main, so when a setting is missing this sets them all and executes this program again with the
/// same arguments (/proc/self/exe); it returns when nothing was missing, when
/// ROADSCHOOL_NATIVE_KERNELS=1, or (with a warning on stderr) when the CPU lacks AVX2 or FMA or the
/// new program could not be started. Call it first thing in main; child processes inherit it.
void PinKernels();

}  // namespace roadschool
