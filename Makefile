# The two commands of the README's quick start, and their helpers.
# Each target creates the virtual environment in .venv and installs into it first what it uses:
# `make demo` rtref and its core dependencies only (CORE); every other target also the extras
# (the viewer, the tests, the plots, Dask, the notebooks) and the browser tests' chromium (STAMP).
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
CORE    = $(VENV)/.core-stamp
STAMP   = $(VENV)/.installed-stamp
# --no-compile: modules are byte-compiled when first imported, not all at install (half the demo's set-up)
PIP     = $(BIN)/python -m pip install --quiet --disable-pip-version-check --no-compile

.PHONY: demo test bench golden notebooks lab clean

NOTEBOOKS ?= notebooks
LAB_PORT  ?= 8888
CHROMIUM  ?= /usr/bin/chromium

$(CORE): pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(PIP) -e .
	touch $(CORE)

$(STAMP): $(CORE)
	$(PIP) -e '.[viewer,test,plots,dask,notebook]'
	@$(MAKE) --no-print-directory chromium
	touch $(STAMP)

# The browser tests drive Debian's chromium (never a downloaded browser). As root with
# apt-get it is installed; otherwise one line says so and those tests skip (fail under CI=true).
.PHONY: chromium
chromium:
	@if [ -x $(CHROMIUM) ]; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  echo "installing Debian's chromium for the browser tests"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) \
	    || echo "could not install chromium: the browser tests will skip (and fail under CI=true)"; \
	else echo "no $(CHROMIUM) (install Debian's chromium as root): the browser tests will skip"; fi

## demo: set up rtref alone, then render the default scene (scenes/whitted.toml) to whitted.png
demo: $(CORE)
	$(BIN)/rtref render scenes/whitted.toml -o whitted.png --stats

## test: set up everything (the extras and the browser tests' chromium), then run the whole test suite
test: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider -n auto --dist loadgroup

## bench: set up, then run the benchmark command
bench: $(STAMP)
	$(BIN)/rtref bench

## golden: regenerate the golden images in tests/golden/
golden: $(STAMP)
	$(BIN)/python -m tests.make_golden

## notebooks: write every lecture and the viewer notebook as .ipynb into notebooks/ (not committed)
notebooks: $(STAMP)
	$(BIN)/python lectures/make_notebooks.py $(NOTEBOOKS)

## lab: write the notebooks, then open JupyterLab on them (the lectures' helpers on the path)
lab: notebooks
	PYTHONPATH=$(CURDIR)/lectures PYVISTA_TRAME_SERVER_PROXY_PREFIX=/proxy/ \
	  $(BIN)/jupyter lab --notebook-dir=$(NOTEBOOKS) --port=$(LAB_PORT) \
	  $$([ "$$(id -u)" = 0 ] && echo --allow-root) $(LAB_FLAGS)

clean:
	rm -rf $(VENV) build *.egg-info $(NOTEBOOKS)
