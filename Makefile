# ndfshade: `make run` sets up a fresh machine and starts the app; `make test` sets up and
# runs the whole test suite. Both are idempotent.
VENV   := .venv
PYTHON := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-$(shell cat pyproject.toml | cksum | cut -d' ' -f1)
# package.json: three.js (served to the three.js material) and the Khronos glTF-Validator (tests)
NODE_STAMP := node_modules/.installed-$(shell cat package.json package-lock.json | cksum | cut -d' ' -f1)
export PYOPENGL_PLATFORM := egl

.PHONY: setup run test test-fast lint docs screenshots bench bench-browser mutants system-packages

setup: system-packages $(STAMP) $(NODE_STAMP)

system-packages:
	@.ci/install-system-packages

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PYTHON) -m pip install --quiet --upgrade pip
	$(PYTHON) -m pip install --quiet -e '.[test]'
	@rm -f $(VENV)/.installed-* && touch $@

$(NODE_STAMP): package.json package-lock.json
	npm ci --silent --no-audit --no-fund
	@rm -f node_modules/.installed-* && touch $@

run: setup
	$(VENV)/bin/ndfshade serve --data data

# The whole suite, TEST_WORKERS files at a time (pytest-xdist; each file on one worker, the load,
# kill, connection and disk-full files on one worker together: tests/conftest.py).
TEST_WORKERS ?= 3
test: setup docs
	$(VENV)/bin/pytest -q -n $(TEST_WORKERS) --dist loadgroup
	node --test tests/js/

# The core's import contracts (pyproject.toml, [tool.importlinter]): layers, the model's forbidden
# imports, no cycles, no server; ruff check and ruff format --check of the core, the server and the
# tests ([tool.ruff]);
# mypy of the core and the server ([tool.mypy]: every function annotated, every body checked);
# tsc of static/js (jsconfig.json: checkJs against JSDoc, not strict; CONTRIBUTING.md says why).
lint: setup
	$(VENV)/bin/lint-imports
	$(VENV)/bin/ruff check ndfshade_core ndfshade_server tests
	$(VENV)/bin/ruff format --check ndfshade_core ndfshade_server tests
	$(VENV)/bin/mypy
	node_modules/.bin/tsc -p jsconfig.json

# The manual (docs/, mkdocs-material) into site/; a broken link or reference fails the build.
docs: setup
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet --site-dir site

# The inner loop (about a minute): the model, NDFs, vectors, meshes and glTF exchange without GL,
# servers or a browser, on every core; then the JS unit tests.
test-fast: setup
	$(VENV)/bin/pytest -q -p no:cacheprovider -n auto -m "not gl and not browser" tests/core tests/vectors tests/mesh tests/exchange
	node --test tests/js/

# The README's screenshots (examples/screenshots), retaken by the browser tests that show them;
# a plain test run saves them to a scratch folder instead, leaving the tree clean.
screenshots: setup
	NDFSHADE_SCREENSHOTS=1 $(VENV)/bin/pytest -q -p no:cacheprovider tests/browser/test_editor.py \
		tests/browser/test_gallery.py tests/browser/test_environment.py tests/browser/test_artist.py \
		tests/browser/test_three_example.py tests/browser/test_gltf_export.py

bench: setup
	$(VENV)/bin/ndfshade bench --markdown examples/bench/bench.md --json examples/bench/bench.json --plot examples/bench/bench.png

# Each known-wrong model (tests/mutants/run.py) must fail a core, a GL and a JS test.
mutants: setup
	$(PYTHON) tests/mutants/run.py

bench-browser: setup
	npm install --silent --prefix tests/bench_browser
	$(PYTHON) tests/bench_browser/bench.py
