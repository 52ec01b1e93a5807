# wgpu-skybox: set-up, run, test and benchmark on a Debian machine (run as root or
# with sudo for the one-time system packages). Every target is idempotent.

VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# lavapipe (software Vulkan), Xvfb, xdotool (real input events for the window tests) and
# the X libraries glfw loads at run time; for the tests only, Chromium (WebGPU on
# SwiftShader: the web page, and three.js).
SYSTEM_PACKAGES := mesa-vulkan-drivers libvulkan1 xvfb xdotool libx11-6 libxrandr2 libxcursor1 \
	libxi6 libxinerama1
TEST_PACKAGES := chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: setup system test-system packages venv run test test-quick bench bench-accuracy bench-atmosphere lint format snapshot clean

# three.js from the npm registry, for the test that shows the same sky images in
# three.js and in wgpu-skybox (tests/skies/test_sky_images.py); never committed.
THREE_VERSION := 0.187.0
THREE := tests/.three/node_modules/three/build/three.module.js
# ESLint for the page's JavaScript (eslint.config.mjs), from the npm registry; never committed.
ESLINT_VERSION := 10.17.0
ESLINT := tests/.node/node_modules/.bin/eslint

setup: system venv

$(THREE):
	@command -v npm >/dev/null || { $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends nodejs npm; }
	npm install --silent --no-audit --no-fund --prefix tests/.three three@$(THREE_VERSION)
	@touch $@

# Install lavapipe (software Vulkan) and Xvfb only when they are missing, so a
# second run needs no network.
$(ESLINT):
	@command -v npm >/dev/null || { $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends nodejs npm; }
	npm install --silent --no-audit --no-fund --prefix tests/.node eslint@$(ESLINT_VERSION)
	@touch $@

system:
	@$(MAKE) --no-print-directory packages PACKAGES="$(SYSTEM_PACKAGES)"

test-system:
	@$(MAKE) --no-print-directory packages PACKAGES="$(TEST_PACKAGES)"

packages:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	python3 -c "import ensurepip, venv" 2>/dev/null || missing="$$missing python3-venv"; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

venv: $(STAMP)

$(STAMP): pyproject.toml
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test]"
	@touch $@

# Opens the window when a display is available, else writes skybox.png.
run: setup
	@if [ -n "$$DISPLAY$$WAYLAND_DISPLAY" ]; then \
	  $(VENV)/bin/wgpu-skybox window; \
	else \
	  $(VENV)/bin/wgpu-skybox snapshot skybox.png && \
	  echo "no display: wrote $$(pwd)/skybox.png"; \
	fi

snapshot: setup
	$(VENV)/bin/wgpu-skybox snapshot skybox.png --time 1

test: setup test-system $(THREE) $(ESLINT)
	$(VENV)/bin/ruff check wgpu_skybox tests
	$(VENV)/bin/ruff format --check wgpu_skybox tests
	$(ESLINT) --config eslint.config.mjs wgpu_skybox/web/page
	$(PY) -m pytest -n auto

# A representative part of the suite (maths, pixels, files, the CLI, every layer but the
# page), under two minutes here with no browser, no window and no signal sweep; CI runs
# all of it (make test). The markers are in pyproject.toml, the layout in docs/testing.md.
test-quick: setup
	$(PY) -m pytest -n auto -m "quick and not (browser or window or slow)"

# Speed (with pygfx beside it), the cost of each scene effect, and the quick accuracy
# studies (about 5 minutes here).
bench: setup
	$(VENV)/bin/wgpu-skybox bench speed --peer
	$(VENV)/bin/wgpu-skybox bench scenes
	$(VENV)/bin/wgpu-skybox bench accuracy --quick
	$(VENV)/bin/wgpu-skybox bench atmosphere --quick
	$(VENV)/bin/wgpu-skybox bench batch --ray

# The full accuracy study, as shown in the README: the table, the plot in docs/, and
# the rows as JSON in bench-results/ (measurements of one machine, not committed).
bench-accuracy: setup
	mkdir -p bench-results
	$(VENV)/bin/wgpu-skybox bench accuracy --json bench-results/accuracy.json --plot docs/accuracy.png

# The atmosphere's full study (about 20 minutes here): the table of docs/accuracy.md and
# the plot docs/atmosphere-accuracy.png.
bench-atmosphere: setup
	mkdir -p bench-results
	$(VENV)/bin/wgpu-skybox bench atmosphere --json bench-results/atmosphere.json --plot docs/atmosphere-accuracy.png

lint: venv $(ESLINT)
	$(VENV)/bin/ruff check wgpu_skybox tests
	$(VENV)/bin/ruff format --check wgpu_skybox tests
	$(ESLINT) --config eslint.config.mjs wgpu_skybox/web/page

format: venv
	$(VENV)/bin/ruff format wgpu_skybox tests
	$(VENV)/bin/ruff check --fix wgpu_skybox tests

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache
