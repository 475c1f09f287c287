# One entry point. Outputs go to build/ (release) and build/asan/ (ASan + UBSan).
#   make run     build and run the default scenario, the paper's robot (installs prerequisites)
#   make run-wheel  the paper's single-wheel scenario
#   make test    build and run every test this machine can run
#   make bench   benchmarks (figures, not pass/fail); make bench-count: instructions per step (callgrind)
#   make bench-rt   lateness figures of wmr-rig at 1 kHz for 60 s (LCM, controller in the loop)
#   make soak       an hour of wmr-rig in real time with a restarting, faulting controller (LCM,
#                   then 10 min over CAN in the VM), cyclictest beside it: out/soak/report.md
#   make demo    wmr-rig + wmr-demo-controller over LCM; make demo-vcan: over CAN in a qemu VM
#   make test-vcan  the CAN integration test natively (where the kernel has vcan)
#   make test-pyhost  a python-can + cantools host script (tests/odrive_host.py) against the rig on
#                the VM's vcan0 through wmr-socketcand (part of make test)
#   make dbc     regenerate rig/odrive-0.5.dbc, rig/odrive-0.6.dbc and rig/wmr.dbc (tools/make_dbc.py)
#   make lcm-spy the LCM type jar and lcm-spy on it; make lcm-spy-check: a smoke test of it under Xvfb
#   make bench-fit  time a 4-parameter wmr-fit to 20 s of synthetic data (~1 min)
#   make regen   regenerate generated/ (kernels, model metadata) and docs/scenario.md's parameter tables
#                from the SymPy models (tools/model/model_*.py)
#   make check-generated   prove generated/ and those tables are what the pinned generator emits
#   make asan    every executable the tests run, under ASan + UBSan: unit tests, fuzz replays, LCM
#                rig test, integration (its wmr-fit test in FIT_QUICK mode), full disk (~5 min + build)
#   make fuzz    libFuzzer (clang) on every input reader, FUZZ_S seconds each (default 60), one
#                harness at a time; prints executions, cov/ft and findings; non-zero if any found
#   make fmu     the robot plant as FMI 3.0 / 2.0 co-simulation FMUs (build/wmr_robot*.fmu, docs/fmu.md);
#                make fmu-test: their tests (part of make test)
#   make deps    install the Debian and Python packages the project needs
#   make python  install the Python package wmr (python/, docs/python.md) into $(PYTHON)'s environment;
#                make python-test: build it into build/python and run its tests (part of make test);
#                make wheel: its sdist and the wheel built from it, build/dist

CC  ?= gcc
CXX ?= g++
PYTHON ?= python3
BUILD ?= build
# -O3: the same bits as -O2 on both paper scenarios (checked), ~20 % fewer instructions per step
OPT ?= -O3
# Eigen's bounds checks (eigen_assert) cost ~10 % of a robot step: off in the release build, on in
# the sanitizer build (make asan), which is where an out-of-range index would be caught.
NDEBUG ?= -DNDEBUG

WARN      = -Wall -Wextra -Werror -Wshadow -Wno-unused-parameter
EIGEN_INC = -I/usr/include/eigen3
# the layers (docs/design.md section 9): the plant library, the scenario runtime, the LCM
# transport, the emulated ODrives, the real-time loop; wmr-fit's parts
RIG_DIRS  = rig/runtime rig/lcm rig/odrive rig/loop
INC       = -Ilib -Igenerated $(addprefix -I,$(RIG_DIRS)) -Itools/fit -I$(BUILD)/lcmgen/c
CFLAGS   += $(OPT) -g -std=c11 -D_POSIX_C_SOURCE=200809L $(WARN) $(INC) $(SAN)
GENFLAGS  = $(OPT) -g -std=c99 -Wall -Wextra -Werror -Wno-unused-variable -Wno-unused-parameter -Igenerated $(SAN)
# EIGEN_RUNTIME_NO_MALLOC everywhere, so tests can forbid heap use inside Eigen (one definition in all TUs)
CXXFLAGS += $(OPT) $(NDEBUG) -g -std=c++17 $(WARN) $(INC) $(EIGEN_INC) -DEIGEN_RUNTIME_NO_MALLOC -fno-exceptions -fno-rtti $(SAN)
LDLIBS    = -llcm -lstdc++ -lm

LIB_SRC  = $(wildcard lib/*.c lib/*.cpp)
GEN_SRC  = $(wildcard generated/*.c)
RT_SRC   = $(wildcard rig/runtime/*.c rig/runtime/*.cpp)
RIG_SRC  = $(wildcard rig/lcm/*.c rig/odrive/*.c rig/loop/*.c)
# the Check suites, one directory per layer they test (tests/lib, tests/runtime, ...), the
# references and the runner at the top
TEST_DIRS = tests tests/lib tests/runtime tests/lcm tests/odrive tests/loop tests/fit
TEST_SRC = $(foreach d,$(TEST_DIRS),$(wildcard $(d)/*.c $(d)/*.cpp))

# LCM bindings: generated at build time from lcmtypes/*.lcm (lcm-gen 1.3.1), never committed.
LCM_TYPES = $(sort $(wildcard lcmtypes/*.lcm))
# earlier versions of a type, for reading logs recorded before it changed (docs/rig.md, "Versions
# of wmr.state_t"): C and Python only; lcm-spy shows the current types
LCM_OLD   = $(sort $(wildcard lcmtypes/old/*.lcm))
LCMGEN    = $(BUILD)/lcmgen
LCM_STAMP = $(LCMGEN)/stamp
LCM_CSRC  = $(patsubst %.lcm,$(LCMGEN)/c/%.c,$(notdir $(LCM_TYPES) $(LCM_OLD)))
LCM_OBJ   = $(patsubst $(LCMGEN)/c/%.c,$(BUILD)/obj/lcmgen/%.o,$(LCM_CSRC))
LCM_JAR   = $(BUILD)/wmr_lcmtypes.jar
LCM_SYSJAR = /usr/share/java/lcm.jar

obj = $(patsubst %,$(BUILD)/obj/%.o,$(basename $(1)))

LIB_OBJ  = $(call obj,$(LIB_SRC))
GEN_OBJ  = $(call obj,$(GEN_SRC))
RT_OBJ   = $(call obj,$(RT_SRC))
RIG_OBJ  = $(call obj,$(RIG_SRC))
TEST_OBJ = $(call obj,$(TEST_SRC))
# the suites' shared headers (heap_guard.h, the references, test_scenario.h): for them only
$(TEST_OBJ): CFLAGS += -Itests -Itests/runtime
$(TEST_OBJ): CXXFLAGS += -Itests -Itests/runtime

# libwmr: the plant; libwmr_runtime: scenarios, setup, the plant runner, inputs, the DEM reader,
# CSV, JSON, output files (no LCM, no sockets: wmr-sim, the FMU and Python need no more);
# librig: the LCM transport, the emulated ODrives and the real-time loop, with the LCM bindings
LIBWMR = $(BUILD)/libwmr.a
LIBRT  = $(BUILD)/libwmr_runtime.a
LIBRIG = $(BUILD)/librig.a

.PHONY: fuzz fuzz-build fuzz-replay all test unit bench bench-count bench-fit bench-rt soak regen check-generated deps deps-check run run-wheel clean asan plots \
        test-vcan test-pyhost dbc demo demo-vcan lcm-spy lcm-spy-check pic-libs fmu fmu-files fmu-test fmu-doc fmu-asan FORCE python python-test
all: $(LIBWMR) $(BUILD)/wmr-sim $(BUILD)/wmr-tests $(BUILD)/wmr-bench $(BUILD)/wmr-fit $(BUILD)/wmr-rig $(BUILD)/wmr-demo-controller \
     $(BUILD)/wmr-socketcand $(LCM_JAR)

$(LCM_STAMP): $(LCM_TYPES) $(LCM_OLD)
	@rm -rf $(LCMGEN) && mkdir -p $(LCMGEN)/c $(LCMGEN)/python
	lcm-gen -c --c-cpath $(LCMGEN)/c --c-hpath $(LCMGEN)/c $(LCM_TYPES) $(LCM_OLD)
	lcm-gen -p --ppath $(LCMGEN)/python $(LCM_TYPES) $(LCM_OLD)
	@touch $@
# the headers are made by the same run: a (no-op) recipe makes make look at their new times, so
# that an object including one is rebuilt when a .lcm file changed
$(LCM_CSRC) $(patsubst %.c,%.h,$(LCM_CSRC)): $(LCM_STAMP)
	@:
# lcm-gen's C is not ours to fix: compile it without -Werror's extra warnings
$(BUILD)/obj/lcmgen/%.o: $(LCMGEN)/c/%.c
	@mkdir -p $(dir $@)
	$(CC) $(OPT) -g -std=c99 -w -I$(LCMGEN)/c $(SAN) -c $< -o $@
# the Java types for lcm-spy (needs javac and Debian's liblcm-java)
$(LCM_JAR): $(LCM_STAMP)
	@rm -rf $(LCMGEN)/java && mkdir -p $(LCMGEN)/java/src $(LCMGEN)/java/classes
	lcm-gen -j --jpath $(LCMGEN)/java/src $(LCM_TYPES)
	javac -nowarn -cp $(LCM_SYSJAR) -d $(LCMGEN)/java/classes $$(find $(LCMGEN)/java/src -name '*.java')
	jar cf $@ -C $(LCMGEN)/java/classes .

$(BUILD)/obj/generated/%.o: generated/%.c
	@mkdir -p $(dir $@)
	$(CC) $(GENFLAGS) -c $< -o $@
$(BUILD)/obj/%.o: %.c | $(LCM_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -MMD -MP -c $< -o $@
$(BUILD)/obj/%.o: %.cpp | $(LCM_STAMP)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -MMD -MP -c $< -o $@

$(LIBWMR): $(LIB_OBJ) $(GEN_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^
$(LIBRT): $(RT_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^
$(LIBRIG): $(RIG_OBJ) $(LCM_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

# Position-independent copies of both libraries, for shared objects that embed the plant (the Python
# extension, the FMU). Same OPT and NDEBUG as the release build: -fPIC changes no floating-point
# operation, so they give wmr-sim's bits.
PIC_BUILD = build/pic
pic-libs:
	$(MAKE) --no-print-directory BUILD=$(PIC_BUILD) SAN=-fPIC $(PIC_BUILD)/libwmr.a $(PIC_BUILD)/libwmr_runtime.a

# The robot plant as FMUs (docs/fmu.md): build/wmr_robot.fmu (FMI 3.0) and build/wmr_robot_fmi2.fmu
# (FMI 2.0), co-simulation, x86_64-linux, from FMU_SCENARIO. Linked from the pic-libs; the FMI
# headers are FMPy's (fmu/requirements.txt), never copied here. Only the fmi* symbols are exported
# (fmu/exports.map); it links the plant and the runtime only (no LCM).
# Another scenario's FMUs get its name and their own build folder (`make fmu FMU_SCENARIO=...`:
# build/wmr_robot_NAME.fmu, build/wmr_robot_NAME_fmi2.fmu), so they sit beside the default ones.
FMU_DEFAULT = rig/scenarios/rig_hills.toml
FMU_SCENARIO ?= $(FMU_DEFAULT)
fmu_name   = $(if $(filter $(abspath $(FMU_DEFAULT)),$(abspath $(1))),wmr_robot,wmr_robot_$(basename $(notdir $(1))))
FMU_NAME   = $(call fmu_name,$(FMU_SCENARIO))
FMU_B      = $(if $(filter wmr_robot,$(FMU_NAME)),build/fmu,build/fmu-$(basename $(notdir $(FMU_SCENARIO))))
ifeq ($(FMU_NAME),wmr_robot_fmi2)
$(error FMU_SCENARIO: a scenario named fmi2.toml would give the default FMI 2 FMU's name; rename it)
endif
FMU_RES    = $(FMU_B)/resources
FMI_INC    = $(shell $(PYTHON) fmu/gen_fmu.py headers)
FMU_CFLAGS = $(OPT) -g -std=c11 -D_POSIX_C_SOURCE=200809L $(WARN) -Ilib -Igenerated -Irig/runtime -I$(FMU_B) -fPIC -fvisibility=hidden
FMU_LIBS   = $(PIC_BUILD)/libwmr_runtime.a $(PIC_BUILD)/libwmr.a
FMU_LDFLAGS = -shared -Wl,--strip-debug -Wl,--version-script=fmu/exports.map -Wl,--no-undefined -Wl,-z,defs
fmu:
	@bash tools/deps.sh check fmu
	$(MAKE) --no-print-directory pic-libs
	$(MAKE) --no-print-directory fmu-files
fmu-files: build/$(FMU_NAME).fmu build/$(FMU_NAME)_fmi2.fmu
# the scenario and its DEM: restaged on every make (FMU_SCENARIO may have changed), rewritten only
# when their content did
FMU_STAMP  = $(FMU_B)/resources.stamp
$(FMU_STAMP): FORCE
	$(PYTHON) fmu/gen_fmu.py stage $(FMU_SCENARIO) $(FMU_RES) $@
FORCE:
$(FMU_B)/obj/fmu_plant.o: fmu/fmu_plant.c fmu/fmu_plant.h
	@mkdir -p $(dir $@)
	$(CC) $(FMU_CFLAGS) -c $< -o $@
$(FMU_B)/obj/describe.o: fmu/describe.c fmu/fmu_plant.h
	@mkdir -p $(dir $@)
	$(CC) $(FMU_CFLAGS) -c $< -o $@
$(FMU_B)/obj/fmi%.o: fmu/fmi%.c fmu/fmu_plant.h $(FMU_B)/xml/fmu_token.h
	$(CC) $(FMU_CFLAGS) -I$(FMU_B)/xml -isystem $(FMI_INC) -c $< -o $@
$(FMU_B)/wmr-fmu-describe: $(FMU_B)/obj/describe.o $(FMU_B)/obj/fmu_plant.o $(FMU_LIBS)
	$(CC) -o $@ $^ -lstdc++ -lm
$(FMU_B)/vars.tsv: $(FMU_B)/wmr-fmu-describe $(FMU_STAMP)
	$(FMU_B)/wmr-fmu-describe $(FMU_RES) > $@.tmp && mv $@.tmp $@
# one run writes the three (each only when its content changes: the front ends are recompiled
# only for a new token); the stamp records the run, the no-op recipe makes make look at their times
$(FMU_B)/xml/stamp: $(FMU_B)/vars.tsv fmu/gen_fmu.py
	$(PYTHON) fmu/gen_fmu.py xml $(FMU_B)/vars.tsv $(FMU_RES) $(FMU_B)/xml
	@touch $@
$(FMU_B)/xml/fmi3.xml $(FMU_B)/xml/fmi2.xml $(FMU_B)/xml/fmu_token.h: $(FMU_B)/xml/stamp
	@:
.SECONDARY: $(FMU_B)/obj/fmi3.o $(FMU_B)/obj/fmi2.o
$(FMU_B)/fmi%/wmr_robot.so: $(FMU_B)/obj/fmi%.o $(FMU_B)/obj/fmu_plant.o $(FMU_LIBS) fmu/exports.map
	@mkdir -p $(dir $@)
	$(CC) $(FMU_LDFLAGS) -o $@ $(filter %.o %.a,$^) -lstdc++ -lm
build/$(FMU_NAME).fmu: $(FMU_B)/fmi3/wmr_robot.so $(FMU_B)/xml/fmi3.xml $(FMU_STAMP) fmu/gen_fmu.py
	$(PYTHON) fmu/gen_fmu.py pack 3 $(FMU_B)/xml/fmi3.xml $< $(FMU_RES) $@
build/$(FMU_NAME)_fmi2.fmu: $(FMU_B)/fmi2/wmr_robot.so $(FMU_B)/xml/fmi2.xml $(FMU_STAMP) fmu/gen_fmu.py
	$(PYTHON) fmu/gen_fmu.py pack 2 $(FMU_B)/xml/fmi2.xml $< $(FMU_RES) $@
# the FMU's own code (core and front ends) under ASan + UBSan, loaded into FMPy's (and libcosim's)
# Python with the sanitizer runtimes preloaded (the plant libraries stay the release pic-libs: the same bits);
# not part of make test
FMU_ASAN   = build/fmu-asan
FMU_SAN    = -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
fmu-asan: fmu $(BUILD)/wmr-sim
	@mkdir -p $(FMU_ASAN)/3 $(FMU_ASAN)/2
	for v in 3 2; do \
	  $(CC) $(subst $(OPT),-O1,$(FMU_CFLAGS)) $(FMU_SAN) -I$(FMU_B)/xml -isystem $(FMI_INC) -shared \
	    -Wl,--version-script=fmu/exports.map -o $(FMU_ASAN)/$$v/wmr_robot.so fmu/fmi$$v.c fmu/fmu_plant.c $(FMU_LIBS) -lstdc++ -lm || exit 1; \
	done
	$(PYTHON) fmu/gen_fmu.py pack 3 $(FMU_B)/xml/fmi3.xml $(FMU_ASAN)/3/wmr_robot.so $(FMU_RES) $(FMU_ASAN)/wmr_robot.fmu
	$(PYTHON) fmu/gen_fmu.py pack 2 $(FMU_B)/xml/fmi2.xml $(FMU_ASAN)/2/wmr_robot.so $(FMU_RES) $(FMU_ASAN)/wmr_robot_fmi2.fmu
	for t in fmu_test fmu_null_test fmu_cosim_test; do \
	  WMR_FMU_DIR=$(FMU_ASAN) ASAN_OPTIONS=detect_leaks=0 \
	    LD_PRELOAD="$$($(CC) -print-file-name=libasan.so) $$($(CC) -print-file-name=libubsan.so)" \
	    $(PYTHON) tests/$$t.py $(BUILD) || exit 1; \
	done
# docs/fmu.md's variables' table, from the default scenario's FMU (fmu-test checks it is current)
fmu-doc: fmu
	$(PYTHON) fmu/gen_fmu.py docs $(FMU_B)/vars.tsv docs/fmu.md
# the FMUs against wmr-sim (bit for bit), FMPy's validator and fmutool's, the error cases, several
# instances; every C entry point with a NULL instance or NULL arrays; then the FMI 2 FMU in libcosim,
# a second importer; then the FMUs of another scenario (an analytic terrain: no DEM packed) against
# wmr-sim on it
FMU_OTHER  = rig/scenarios/soak_sines.toml
fmu-test: fmu $(BUILD)/wmr-sim
	$(PYTHON) fmu/gen_fmu.py docs $(FMU_B)/vars.tsv docs/fmu.md --check
	$(PYTHON) tests/fmu_test.py $(BUILD)
	$(PYTHON) tests/fmu_null_test.py $(BUILD)
	$(PYTHON) tests/fmu_cosim_test.py $(BUILD)
	$(MAKE) --no-print-directory fmu-files FMU_SCENARIO=$(FMU_OTHER)
	$(PYTHON) tests/fmu_scenario_test.py $(BUILD) $(FMU_OTHER) build/$(call fmu_name,$(FMU_OTHER)).fmu build/$(call fmu_name,$(FMU_OTHER))_fmi2.fmu
# The Python package (python/): pybind11, built by setuptools against the pic libraries (setup.py
# runs make pic-libs itself, so `pip install ./python` alone works too). python-test installs it
# into build/python, not into the environment, and compares it with this build's wmr-sim.
.PHONY: wheel python-wheel-test python-flags python-flags-pic
PY_BUILD = build/python
PY_DIST  = build/dist
python:
	@bash tools/deps.sh check python
	$(PYTHON) -m pip install --no-build-isolation --no-deps ./python
python-test: $(BUILD)/wmr-sim $(BUILD)/wmr-rig
	@bash tools/deps.sh check python
	rm -rf $(PY_BUILD) && $(PYTHON) -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps --target $(PY_BUILD) ./python
	cd python/tests && PYTHONPATH=$(CURDIR)/$(PY_BUILD) WMR_SIM=$(CURDIR)/$(BUILD)/wmr-sim $(PYTHON) -m pytest -q -p no:cacheprovider .
	PYTHON=$(PYTHON) bash tests/python_lcm_test.sh $(BUILD) $(PY_BUILD)
	PYTHON=$(PYTHON) bash tests/python_wheel_test.sh $(BUILD)
# the sdist (self-contained: the libraries' sources and these flags in it) and the wheel built
# from it, as a user's pip would, into build/dist
wheel:
	@bash tools/deps.sh check python
	rm -rf $(PY_DIST) && $(PYTHON) -m build --no-isolation --outdir $(PY_DIST) python
# (python-test's last step alone) the sdist built into a wheel outside the repository without
# make, installed into a fresh venv, the package's tests run there against this build's wmr-sim
python-wheel-test: $(BUILD)/wmr-sim
	@bash tools/deps.sh check python
	PYTHON=$(PYTHON) bash tests/python_wheel_test.sh $(BUILD)
# what setup.py writes into the sdist: the compilers, the pic-libs' flags (as make gives them to
# those objects) and each library's sources, KEY=VALUE lines
python-flags:
	@$(MAKE) -s --no-print-directory BUILD=$(PIC_BUILD) SAN=-fPIC python-flags-pic
python-flags-pic:
	@printf '%s\n' 'CC=$(CC)' 'CXX=$(CXX)' 'CFLAGS=$(CFLAGS)' 'GENFLAGS=$(GENFLAGS)' 'CXXFLAGS=$(CXXFLAGS)' \
	  'LIBWMR_SRC=$(LIB_SRC) $(GEN_SRC)' 'RT_SRC=$(RT_SRC)'

$(BUILD)/wmr-sim: $(BUILD)/obj/rig/main_sim.o $(LIBRT) $(LIBWMR)
	$(CXX) $(SAN) -o $@ $^ $(LDLIBS)

# wmr-rig: the real-time plant (LCM, SocketCAN); wmr-demo-controller: example firmware for it
$(BUILD)/wmr-rig: $(BUILD)/obj/rig/main_rig.o $(LIBRIG) $(LIBRT) $(LIBWMR)
	$(CXX) $(SAN) -o $@ $^ $(LDLIBS)
# (its main is the loop; the rest of it in rig/controller_*.c)
CTL_PARTS = $(call obj,$(addprefix rig/,controller_args.c controller_law.c controller_lcm.c controller_can.c))
$(BUILD)/wmr-demo-controller: $(BUILD)/obj/rig/main_controller.o $(CTL_PARTS) $(LIBRIG) $(LIBRT) $(LIBWMR)
	$(CXX) $(SAN) -o $@ $^ $(LDLIBS)

# wmr-socketcand: a SocketCAN interface on a TCP port in socketcand's protocol (python-can's
# "socketcand" interface), run inside the CAN VM to reach its vcan0 from this host
# (with the executables' command-line reader only: the guest needs no other part of the rig)
$(BUILD)/wmr-socketcand: $(BUILD)/obj/tools/vm/wmr-socketcand.o $(BUILD)/obj/tools/vm/socketcand_client.o $(BUILD)/obj/rig/runtime/cli.o
	$(CC) $(SAN) -o $@ $^

# wmr-fit: parameter fitting to a logged trajectory (NLopt). tools/fit/fit.c is its main; the unit tests
# link the readers, the identification, the report, the assessment and its statistics, the fuzz
# harnesses of the readers fit_read.o
FIT_PARTS = $(call obj,$(addprefix tools/fit/,fit_read.c fit_ident.cpp fit_report.c fit_json.c fit_fitted.c fit_assess.c fit_quality.c fit_names.c))
$(BUILD)/wmr-fit: $(BUILD)/obj/tools/fit/fit.o $(BUILD)/obj/tools/fit/fit_args.o $(BUILD)/obj/tools/fit/fit_drive.o $(FIT_PARTS) $(LIBRIG) $(LIBRT) $(LIBWMR)
	$(CXX) $(SAN) -o $@ $^ -lnlopt $(LDLIBS)

CHECK_LIBS = $(shell pkg-config --libs check 2>/dev/null || echo -lcheck -lsubunit -lrt -lpthread -lm)
$(BUILD)/wmr-tests: $(TEST_OBJ) $(FIT_PARTS) $(LIBRIG) $(LIBRT) $(LIBWMR)
	$(CXX) $(SAN) -o $@ $^ $(CHECK_LIBS) $(LDLIBS)

$(BUILD)/obj/tools/bench.o: tools/bench.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -DWMR_BUILD_FLAGS='"$(BENCH_FLAGS)"' -c $< -o $@
$(BUILD)/wmr-bench: $(BUILD)/obj/tools/bench.o $(LIBWMR)
	$(CXX) $(SAN) -o $@ $^ $(LDLIBS)

# Fuzzing (tests/fuzz/): one harness per reader or decoder of outside input. `make fuzz` builds them
# with clang and libFuzzer in build/fuzz; `make test` / `make asan` replay the seed corpora and past
# crashers through the same harnesses with a plain driver (no clang needed).
FUZZ_NAMES  = scenario dem commands trajectory lcmlog odrive gate
FUZZ_S     ?= 60
FUZZ_SAN    = -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# the generated kernels are no input reader: uninstrumented and optimized they make the setup of
# every scenario input several times faster, and their branches are no coverage worth chasing
FUZZ_GENFLAGS = -O2 -g -std=c99 -w -Igenerated
FUZZ_COMMON = $(BUILD)/obj/tests/fuzz/fuzz_common.o
FUZZ_REPLAY = $(patsubst %,$(BUILD)/replay-%,$(FUZZ_NAMES))
# reached only through the pattern rules below: keep them, or make deletes and rebuilds them
.PRECIOUS: $(BUILD)/obj/tests/fuzz/%.o
# (objects before the libraries: the readers' harnesses add wmr-fit's fit_read.o after them)
$(BUILD)/fuzz-%: $(BUILD)/obj/tests/fuzz/fuzz_%.o $(FUZZ_COMMON) $(LIBRIG) $(LIBRT) $(LIBWMR)
	$(CXX) $(SAN) -fsanitize=fuzzer -o $@ $(filter-out %.a,$^) $(filter %.a,$^) -lnlopt $(LDLIBS)
$(BUILD)/replay-%: $(BUILD)/obj/tests/fuzz/fuzz_%.o $(FUZZ_COMMON) $(BUILD)/obj/tests/fuzz/replay.o $(LIBRIG) $(LIBRT) $(LIBWMR)
	$(CXX) $(SAN) -o $@ $(filter-out %.a,$^) $(filter %.a,$^) -lnlopt $(LDLIBS)
$(BUILD)/fuzz-trajectory $(BUILD)/fuzz-lcmlog $(BUILD)/replay-trajectory $(BUILD)/replay-lcmlog: $(BUILD)/obj/tools/fit/fit_read.o
fuzz-build:
	@bash tools/deps.sh check fuzz
	$(MAKE) BUILD=build/fuzz CC=clang CXX=clang++ OPT=-O1 SAN="$(FUZZ_SAN)" GENFLAGS="$(FUZZ_GENFLAGS)" \
	  $(patsubst %,build/fuzz/fuzz-%,$(FUZZ_NAMES))
fuzz: fuzz-build
	bash tests/fuzz/fuzz.sh run build/fuzz $(FUZZ_S) $(FUZZ_NAMES)
fuzz-replay: $(FUZZ_REPLAY)
	bash tests/fuzz/fuzz.sh replay $(BUILD) $(FUZZ_NAMES)

deps:
	bash tools/deps.sh install
deps-check:
	@bash tools/deps.sh check

# Unit tests (Check), then the generator reproducibility check, then the runner's integration tests.
unit: deps-check $(BUILD)/wmr-tests
	$(BUILD)/wmr-tests
test: deps-check all $(FUZZ_REPLAY)
	$(BUILD)/wmr-tests
	bash tests/fuzz/fuzz.sh replay $(BUILD) $(FUZZ_NAMES)
	$(MAKE) --no-print-directory check-generated
	$(PYTHON) tools/make_dbc.py --check
	$(PYTHON) tools/check_layout.py
	bash tests/integration.sh $(BUILD)
	bash tests/smooth_dem_test.sh $(BUILD)
	bash tests/disk_full_test.sh $(BUILD)
	bash tests/rig_lcm_test.sh $(BUILD)
	bash tests/rig_vcan_test.sh $(BUILD)
	$(PYTHON) tests/odrive_host_selftest.py
	bash tests/rig_pyhost_test.sh $(BUILD)
	$(MAKE) --no-print-directory fmu-test
	$(MAKE) --no-print-directory python-test

# the CAN test natively, on a machine whose kernel has vcan (the VM is what make test uses here)
test-vcan: deps-check all
	bash tests/rig_vcan_test.sh $(BUILD) --native

# a Python host script (python-can over socketcand, cantools with rig/odrive-0.6.dbc) against the rig
# on the VM's vcan0 (also in make test);
# PYHOST_FLAGS=--fake: against tests/odrive_fake.py instead of the rig; --native: on this host's vcan0
PYHOST_FLAGS ?=
test-pyhost: deps-check all
	$(PYTHON) tests/odrive_host_selftest.py
	bash tests/rig_pyhost_test.sh $(BUILD) $(PYHOST_FLAGS)

# the DBC files from their table (make test checks that they are current)
dbc:
	$(PYTHON) tools/make_dbc.py

# rig + controller over LCM in real time (a private network namespace); over CAN in the VM
demo: deps-check all
	bash tools/demo.sh $(BUILD)
demo-vcan: deps-check all
	bash tools/demo_vcan.sh $(BUILD)
# lcm-spy with the generated Java types (needs a display). Started with java itself, on Debian's
# jars only: /usr/bin/lcm-spy passes -Xincgc, which Java 17 refuses, and the lcm-spy of pip's lcm
# brings jars of its own. jchart2d (libjchart2d-java, which liblcm-java does not pull in) draws the
# message viewer's charts. LCM_URL=udpm://... for another bus (default: $$LCM_DEFAULT_URL, else
# LCM's). lcm-spy-check: a smoke test under Xvfb (~10 s), not part of make test.
LCM_SPY_CP = $(LCM_JAR):$(LCM_SYSJAR):/usr/share/java/jchart2d.jar
LCM_SPY    = java -Djava.net.preferIPv4Stack=true -Xmx128m -Xms64m -ea -cp $(LCM_SPY_CP) lcm.spy.Spy
lcm-spy: $(LCM_JAR)
	@bash tools/deps.sh check spy
	$(LCM_SPY)$(if $(LCM_URL), --lcm-url='$(LCM_URL)')
lcm-spy-check: $(LCM_JAR) $(BUILD)/wmr-rig
	@bash tools/deps.sh check spy-check
	bash tests/lcm_spy_check.sh $(BUILD) $(LCM_SPY)

asan:
	$(MAKE) BUILD=build/asan OPT=-O1 NDEBUG= SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
	  build/asan/wmr-tests build/asan/wmr-sim build/asan/wmr-rig build/asan/wmr-demo-controller build/asan/wmr-fit \
	  $(patsubst %,build/asan/replay-%,$(FUZZ_NAMES))
	build/asan/wmr-tests
	bash tests/fuzz/fuzz.sh replay build/asan $(FUZZ_NAMES)
	bash tests/rig_lcm_test.sh build/asan
	FIT_QUICK=1 bash tests/integration.sh build/asan
	bash tests/disk_full_test.sh build/asan

BENCH_FLAGS = $(CXX) $(OPT) $(NDEBUG), kernels $(CC) $(OPT) -std=c99
bench: deps-check all
	$(BUILD)/wmr-bench
	WMR_FLAGS="$(BENCH_FLAGS)" bash tools/bench_count.sh $(BUILD)
# instructions per step (callgrind): the speed figure that does not depend on the machine's load
bench-count: deps-check $(BUILD)/wmr-sim
	WMR_FLAGS="$(BENCH_FLAGS)" bash tools/bench_count.sh $(BUILD)

# not part of test: the real-time loop's lateness at 1 kHz and 10 kHz, 60 s each, controller in
# the loop; a 10 kHz lockstep run replayed bit for bit
bench-rt: deps-check all
	@bash tools/deps.sh check soak
	WMR_FLAGS="$(BENCH_FLAGS)" bash tools/bench_rt.sh $(BUILD) 60

# not part of test: a real-time soak with a restarting, faulting controller (tools/soak.sh): over
# LCM for SOAK_S s (default 1 hour), then over CAN in the VM for SOAK_CAN_S s (default 10 min);
# cyclictest beside the rig; report in out/soak/report.md. SOAK_SEGMENT: seconds per controller
SOAK_S ?= 3600
SOAK_CAN_S ?= 600
SOAK_SEGMENT ?= 30
soak: deps-check all
	@bash tools/deps.sh check soak
	SOAK_SEGMENT=$(SOAK_SEGMENT) WMR_FLAGS="$(BENCH_FLAGS)" bash tools/soak.sh $(BUILD) $(SOAK_S) $(SOAK_CAN_S)

# not part of test: one fit of k_1, k_2, c_1, c_2 to 20 s at dt = 1 ms (tools/bench_fit.sh)
bench-fit: deps-check all
	WMR_FLAGS="$(BENCH_FLAGS)" bash tools/bench_fit.sh $(BUILD)

# The paper's section 5 (the robot); run-wheel: section 2 (one wheel).
run: deps-check $(BUILD)/wmr-sim
	$(BUILD)/wmr-sim rig/scenarios/paper_wmr.toml --out out/paper_wmr
run-wheel: deps-check $(BUILD)/wmr-sim
	$(BUILD)/wmr-sim rig/scenarios/paper_wheel.toml --out out/paper_wheel

plots: run run-wheel
	$(PYTHON) tools/plot_wmr.py out/paper_wmr --terrain rig/terrains/hills.asc
	$(PYTHON) tools/plot_wheel.py out/paper_wheel --terrain rig/terrains/hills.asc

# Regeneration is deterministic: fixed hash seed, sorted symbol order in the generator.
regen:
	PYTHONHASHSEED=0 $(PYTHON) tools/model/gen_kernels.py --out generated --doc docs/scenario.md
check-generated:
	@rm -rf $(BUILD)/regen && mkdir -p $(BUILD)/regen
	PYTHONHASHSEED=0 $(PYTHON) tools/model/gen_kernels.py --out $(BUILD)/regen --doc docs/scenario.md --doc-out $(BUILD)/regen-scenario.md
	diff -r generated $(BUILD)/regen && echo "check-generated: generated/ is byte-identical to the generator's output"
	diff docs/scenario.md $(BUILD)/regen-scenario.md && echo "check-generated: docs/scenario.md's parameter tables are current"

clean:
	rm -rf build out

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
