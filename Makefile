# roadschool: the two set-up commands of README.md.
#   make demo   installs what is missing, builds, runs the default benchmark
#   make test   installs what is missing, builds, runs every test
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: all deps build demo test bench clean

all: build

deps:
	@scripts/install-deps

$(BUILD)/Makefile: CMakeLists.txt
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/Makefile
	cmake --build $(BUILD) -j $(JOBS)

# the math kernels every roadschool process runs (src/core/kernels.cc, docs/determinism.md), set
# here so that test programs start with them instead of restarting themselves to get them
PINNED_KERNELS = OPENBLAS_CORETYPE=Haswell ONEDNN_MAX_CPU_ISA=AVX2 DNNL_MAX_CPU_ISA=AVX2 ATEN_CPU_CAPABILITY=avx2

test: build
	cd $(BUILD) && env $(PINNED_KERNELS) ctest --output-on-failure -j $(JOBS)

demo: build
	@scripts/demo $(BUILD)

bench: build
	$(BUILD)/roadschool bench

clean:
	rm -rf $(BUILD)
