# Two entry points for a fresh machine with Python 3.11+ and make:
#   make run   - the main job: the paper's experiments, then a short nightly (paper and
#                regression suites plus a small generated campaign) with its HTML report
#   make test  - the default test suite (a few minutes; `make test-slow` runs the slow tier)
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test test-slow venv bench docs docs-quick browser clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(BIN)/mvff paper --out reports/paper
	$(BIN)/mvff nightly --profile ci --out reports/nightly

# Headless Chromium for the report's browser test (Debian packages; needs root). Without it the
# browser test is skipped, not failed.
browser:
	@if [ -x /usr/bin/chromium ]; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then bash .ci/install-browser.sh; \
	else echo "note: /usr/bin/chromium missing and not root: the browser test will be skipped"; fi

test: $(STAMP) browser
	$(BIN)/python -m pytest -q

# The slow tier (tests marked `slow`: whole campaigns and long runs); CI runs it after `make test`.
test-slow: $(STAMP) browser
	$(BIN)/python -m pytest -q --tier slow

bench: $(STAMP)
	$(BIN)/python -m benchmarks

# The measured blocks of docs/ (harness.experiments.docs_blocks lists them and prints each one's CPU
# s; DOCS="--only NAME" picks some). Full size: 1,210 CPU s, each generator measured at full size in
# its own run at nice 10 (oracle validity 433, benchmark table 335, performance targets 160,
# rule-base tables 134, the six others 149); about half an hour of wall on a shared 2-core machine.
# docs-quick runs each at the smaller size its stamp names: 253 CPU s in all, measured as one run
# (8 min of wall), the benchmark table's 67 CPU s the largest.
docs: $(STAMP)
	nice -n 10 $(BIN)/python -m harness.experiments.docs_blocks $(DOCS)

docs-quick: $(STAMP)
	nice -n 10 $(BIN)/python -m harness.experiments.docs_blocks --quick $(DOCS)

clean:
	rm -rf $(VENV) build *.egg-info
