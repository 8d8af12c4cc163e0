# Thin wrapper over CMake. `make demo` runs a paper scenario end to end; `make test` runs the
# whole suite. Both first install any missing Debian package, then configure and build
# incrementally in build/.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
SCENARIO ?= config/scenarios/4_1_side_by_side.yaml
# Debian's python3 (numpy, scipy, matplotlib), not whatever python3 comes first on PATH.
PYTHON3 ?= $(shell test -x /usr/bin/python3 && echo /usr/bin/python3 || echo python3)
VALIDATE_ARGS ?=

.PHONY: all deps venv configure build demo test bench figures validate robot robot-build deb view viewer-screenshot spy clean

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo $(CMAKE_FLAGS)

configure: deps $(BUILD)/build.ninja

# build/venv: Debian's python3 plus the pinned wheels Debian lacks (scripts/venv-requirements.txt).
venv: deps
	@bash scripts/install-venv.sh $(BUILD)

build: configure venv
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	@bash scripts/demo.sh $(BUILD) $(SCENARIO)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

bench: build
	@bash scripts/bench.sh $(BUILD)

# The paper's section 5.1 and 5.2 figures (out/figures/*.png).
figures: build
	@bash scripts/figures.sh $(BUILD) out/figures

# shoal against the authors' simulator: docs/VALIDATION.md and docs/validation/*.png.
validate: build
	PYTHONPATH=$(abspath $(BUILD))/python $(PYTHON3) scripts/validate.py --bin $(BUILD)/bin \
	  -j $(JOBS) $(VALIDATE_ARGS)

# The viewer: `make view LOG=out/run.lcmlog` opens a recorded run (or a .rrd), `make view` joins
# the running bus (shoal-view live). Then open the URL it prints.
view: build
	@if [ -n "$(LOG)" ]; then $(BUILD)/bin/shoal-view serve $(LOG); else $(BUILD)/bin/shoal-view live; fi

# docs/viewer.png, the README's screenshot: the rendered hexagon (seed 0) in the viewer, its last
# 60 of 300 s, in headless Chromium (test/view/browser_test.py).
viewer-screenshot: build
	$(BUILD)/venv/bin/python3 test/view/browser_test.py --bin $(BUILD)/bin --duration 300 \
	  --from 240 --speed 20 --wait-s 300 --artifact docs/viewer.png

# LCM's spy on shoal's channels (installs liblcm-java and a JDK the first time): `make spy`,
# `make spy URL='udpm://239.255.76.67:7869?ttl=0'` for robot 1's camera bus.
spy: build
	@bash scripts/lcm-spy.sh $(BUILD) $(if $(URL),--lcm-url '$(URL)')

# The robot-side processes alone, as on the robot: no Bullet, no OSMesa. `make robot` builds
# them for this machine into build-robot/ and tests them; `make robot ARCH=amd64|arm64|armel`
# into build-robot-ARCH/, the ARM ones cross-built against a sysroot of that architecture's
# Debian 12 packages (scripts/robot-sysroot.sh, cmake/toolchains/) and tested under qemu-user,
# in the loop with this machine's simulator (so the host build comes first).
# `make deb ARCH=...` packages a robot build as build-robot-ARCH/shoal-robot_VERSION_ARCH.deb.
ARCH ?=
CROSS := $(filter arm64 armel,$(ARCH))
robot-build: $(if $(CROSS),build)
ifeq ($(strip $(ARCH)),)
	@bash scripts/install-deps.sh
	cmake -S . -B $(BUILD)-robot -G Ninja -DSHOAL_BUILD_SIM=OFF -DSHOAL_BUILD_BENCHMARKS=OFF
	cmake --build $(BUILD)-robot -j $(JOBS)
else ifeq ($(ARCH),amd64)
	@bash scripts/install-deps.sh --robot-only
	cmake --preset robot-amd64
	cmake --build --preset robot-amd64 -j $(JOBS)
else ifneq ($(CROSS),)
	@bash scripts/install-deps.sh --cross $(ARCH)
	@bash scripts/robot-sysroot.sh $(ARCH) build-robot-$(ARCH)/sysroot
	cmake --preset robot-$(ARCH) -DSHOAL_HOST_BIN=$(abspath $(BUILD))/bin
	cmake --build --preset robot-$(ARCH) -j $(JOBS)
else
	@echo "ARCH must be amd64, arm64 or armel (or unset: this machine, in build-robot/)" >&2; exit 2
endif

robot: robot-build
ifeq ($(strip $(ARCH)),)
	cd $(BUILD)-robot && ctest --output-on-failure -j $(JOBS)
else
	ctest --preset robot-$(ARCH) -j $(JOBS) --timeout 900
endif

deb: robot-build
	@bash scripts/make-deb.sh $(if $(ARCH),$(ARCH),$$(dpkg --print-architecture)) \
	  $(if $(ARCH),build-robot-$(ARCH),$(BUILD)-robot)

clean:
	rm -rf $(BUILD) $(BUILD)-robot build-robot-amd64 build-robot-arm64 build-robot-armel
