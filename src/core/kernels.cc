#include "roadschool/core/kernels.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

namespace roadschool {

const std::vector<KernelSetting>& PinnedKernelSettings() {
  static const std::vector<KernelSetting> settings = {
      {"OPENBLAS_CORETYPE", "Haswell"},  // OpenBLAS (DYNAMIC_ARCH): the Haswell kernels
      {"ONEDNN_MAX_CPU_ISA", "AVX2"},    // oneDNN >= 2.5, inside libtorch: no AVX-512 code paths
      {"DNNL_MAX_CPU_ISA", "AVX2"},      // the same, the name older oneDNN reads
      {"ATEN_CPU_CAPABILITY", "avx2"},   // ATen's own vectorised kernels
  };
  return settings;
}

namespace {

bool NativeRequested() {
  const char* v = std::getenv(kNativeKernelsVariable);
  return v && std::strcmp(v, "1") == 0;
}

bool CpuHasAvx2Fma() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

// this process's arguments, as the kernel keeps them
std::vector<std::string> OwnArguments() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (size_t begin = 0; begin < all.size();) {
    const size_t end = all.find('\0', begin);
    args.push_back(all.substr(begin, end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return args;
}

}  // namespace

bool KernelsPinned() {
  for (const KernelSetting& s : PinnedKernelSettings()) {
    const char* v = std::getenv(s.name);
    if (!v || std::strcmp(v, s.value) != 0) return false;
  }
  return true;
}

std::string KernelsDescription() {
  if (KernelsPinned()) return "avx2 (pinned)";
  return NativeRequested() ? "native (ROADSCHOOL_NATIVE_KERNELS=1)" : "native (not pinned)";
}

void PinKernels() {
  if (NativeRequested() || KernelsPinned()) return;
  if (!CpuHasAvx2Fma()) {
    std::fprintf(stderr,
                 "roadschool: warning: this CPU has no AVX2/FMA: the math kernels cannot be pinned, and "
                 "scores may differ from other machines' (docs/determinism.md)\n");
    return;
  }
  for (const KernelSetting& s : PinnedKernelSettings()) setenv(s.name, s.value, 1);
  std::vector<std::string> args = OwnArguments();
  if (args.empty()) return;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  execv("/proc/self/exe", argv.data());
  // only on failure: this process goes on with the libraries it loaded natively
  std::fprintf(stderr, "roadschool: warning: cannot restart with pinned math kernels (%s); scores may differ "
               "from other machines'\n", std::strerror(errno));
}

}  // namespace roadschool
