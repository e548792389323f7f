# ccsubdiv — quick start: `make demo`, `make test` (a fresh Debian machine is enough:
# each target installs what it needs when it is missing).
SHELL := /bin/bash
NODE_DEPS := node_modules/.package-lock.json
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all build lint test demo viewer bench bench-full deps apt-deps usd-deps harness clean docs docs-api fuzz mutation device-pack

all: build

# npm packages, from the lock file (again whenever the lock changes).
$(NODE_DEPS): package.json package-lock.json
	npm ci --no-audit --no-fund
	@touch $@

# Debian packages the tests need, installed when missing: g++ and OpenSubdiv (the reference);
# chromium for its SwiftShader Vulkan driver and libvulkan1 (WebGPU on the CPU, for the GPU
# tests and `ccsubdiv render`; Dawn refuses Mesa's llvmpipe).
apt-deps:
	@missing=""; \
	command -v g++ >/dev/null 2>&1 || missing="$$missing g++"; \
	[ -f /usr/include/opensubdiv/far/topologyRefiner.h ] || missing="$$missing libosd-dev"; \
	[ -f /usr/lib/chromium/vk_swiftshader_icd.json ] || missing="$$missing chromium"; \
	ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1 ' || [ -e /usr/lib/x86_64-linux-gnu/libvulkan.so.1 ] || missing="$$missing libvulkan1"; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && $(SUDO) DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi

# Pixar's usd-core (Python module pxr), installed when missing: the USD conformance test
# (test/conformance/usd-core.test.ts) has it write stages that our reader must read. Installed
# into the python3 the tests run; Debian's externally managed Python needs
# --break-system-packages, which older pips do not know (then the plain install).
usd-deps:
	@python3 -c 'import pxr' 2>/dev/null || { \
	  echo "installing Python package: usd-core"; \
	  python3 -m pip --version >/dev/null 2>&1 || { $(SUDO) apt-get update -qq && $(SUDO) DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-pip; }; \
	  python3 -m pip install -q --break-system-packages usd-core 2>/dev/null || python3 -m pip install -q usd-core; \
	  python3 -c 'import pxr'; }

deps: $(NODE_DEPS)

build: $(NODE_DEPS)
	npm run --silent build

harness: apt-deps
	sh test/conformance/build.sh

# The API reference (TypeDoc, build/api) is built with warnings as errors, so a public name
# without docs reachable from it, or a broken {@link}, fails here; test/package packs the
# tarball and runs publint and arethetypeswrong on it.
# Biome (biome.jsonc): formatting and lint rules over src/, test/, viewer/, bench/, scripts/ and
# examples/; `npm run format` applies its fixes.
lint: $(NODE_DEPS)
	npm run --silent lint

test: build harness usd-deps lint
	npm run --silent typecheck
	npm run --silent docs:api
	npx vitest run --exclude 'test/browser/**'
	@# The browser tests time the page's main thread (the viewer's longest task): alone, one file at a time.
	npx vitest run test/browser --maxWorkers 1

# The CLI demo, then the viewer on Vite's dev server until Ctrl-C (from a terminal; elsewhere,
# e.g. CI, it says how to start it instead of serving forever).
demo: build
	node dist/cli/main.js demo
	@if [ -t 0 ] && [ -t 1 ]; then node scripts/viewer.mjs; \
	else echo; echo "viewer: not served (not an interactive terminal): 'make viewer' serves it until Ctrl-C"; fi

# The viewer (viewer/) on Vite's dev server, with ../shared/meshes; prints its URL.
viewer: $(NODE_DEPS)
	node scripts/viewer.mjs

# The benchmark tables (docs/benchmarks.md): about 10 minutes on SwiftShader. The scaling
# bench's GPU columns stop at 10 k faces here; `make bench-full` adds the GPU frames to 1 M faces,
# the adaptive-vs-fixed comparison (docs/adaptive.md) and the displacement pictures and
# cost (docs/displacement.md, docs/adaptive.md), about 35 minutes more on SwiftShader.
bench: build harness
	sh bench/build-osd.sh
	node bench/refine.mjs
	node bench/plan.mjs
	node bench/scaling.mjs --gpu-max 11000
	node bench/scaling.mjs --valence --gpu-max 11000
	node bench/gpu.mjs
	node bench/tuning.mjs
	for m in suzanne bigguy monsterfrog imrod; do node bench/cpu.mjs --model $$m || exit 1; done

bench-full: bench
	node bench/scaling.mjs
	node bench/adaptive.mjs
	node bench/displacement.mjs
	node bench/displacement-adaptive.mjs

# What `ccsubdiv bench` needs on a lent accelerator machine, packed into .device/ (docs/gpu.md, "Speed").
device-pack: $(NODE_DEPS)
	sh bench/device-pack.sh

clean:
	rm -rf dist build viewer/dist

# Regenerate the conformance tables in docs/ from a fresh test run.
docs: build harness
	npx vitest run test/conformance
	node test/conformance/write-doc.mjs
	node bench/figures.mjs
	node scripts/model-pictures.mjs

# The API reference from the TSDoc comments: build/api/index.html.
docs-api: $(NODE_DEPS)
	npm run --silent docs:api

# Mutation testing of the CPU core (issue 26; not in `make test`): MUTATE=rules,refine,... picks
# modules (default all five); scores in build/mutation/*.json, summary in docs/robustness.md.
mutation: build harness
	nice -n 19 npx stryker run stryker.config.mjs

# A long fuzz run (the short one is part of `make test`) with a fresh seed: prints cases tried
# and outcomes and appends its tally (seed, cases, crashes, hangs, time) to docs/robustness.md.
# One worker thread unless FUZZ_WORKERS says more (for an otherwise idle machine).
fuzz: $(NODE_DEPS)
	node scripts/fuzz.mjs --runs $${FUZZ_RUNS:-20000} --workers $${FUZZ_WORKERS:-1}
