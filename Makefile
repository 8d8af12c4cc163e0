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

.PHONY: all deps venv configure build demo test bench figures validate robot view viewer-screenshot spy clean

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
	$(PYTHON3) scripts/validate.py --bin $(BUILD)/bin -j $(JOBS) $(VALIDATE_ARGS)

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

# The robot-side processes alone, as on the robot: no Bullet, no OSMesa.
robot: deps
	cmake -S . -B $(BUILD)-robot -G Ninja -DSHOAL_BUILD_SIM=OFF -DSHOAL_BUILD_BENCHMARKS=OFF
	cmake --build $(BUILD)-robot -j $(JOBS)
	cd $(BUILD)-robot && ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) $(BUILD)-robot
