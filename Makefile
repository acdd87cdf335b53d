# roadschool: the two set-up commands of README.md.
#   make demo   installs what is missing, builds, runs the default benchmark
#   make test   installs what is missing, builds, runs every test
#   make fuzz   fuzzes the suite loader, run-log reader and results reader (FUZZ_SECONDS each, default 600)
#   make fuzz-libfuzzer   the same under libFuzzer with sanitizers (clang)
#   make cluster-test   the Slurm recipes under a single-node Slurm started for it (root; docs/cluster.md)
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: all deps build demo test cluster-test fuzz fuzz-libfuzzer bench clean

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

# the cluster test alone (make test runs it too), with its progress and figures
cluster-test: build
	env $(PINNED_KERNELS) tests/cluster/slurm_test.sh $(BUILD)/roadschool .

# the mutation loop of tests/fuzz/fuzz_test.cc, for FUZZ_SECONDS per target, at the lowest priority;
# inputs are kept in $(BUILD)/fuzz/<target>/ (the last one read is the one that failed, if any)
FUZZ_SECONDS ?= 600
fuzz: build
	FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_OUT=$(abspath $(BUILD))/fuzz nice -n 19 $(BUILD)/tests/fuzz_test

# the same three readers under libFuzzer with ASan and UBSan (clang-14 and libclang-rt-14-dev)
fuzz-libfuzzer: build
	FUZZ_SECONDS=$(FUZZ_SECONDS) scripts/fuzz-libfuzzer $(BUILD)

demo: build
	@scripts/demo $(BUILD)

bench: build
	$(BUILD)/roadschool bench

clean:
	rm -rf $(BUILD)
