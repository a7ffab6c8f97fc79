# The two commands of the README's quick start, and their helpers.
# Each target creates the virtual environment in .venv and installs rtref into it first.
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
STAMP   = $(VENV)/.installed-stamp

.PHONY: demo test bench golden clean

$(STAMP): pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[viewer,test,plots,dask]'
	touch $(STAMP)

## demo: set up, then render the default scene (scenes/whitted.toml) to whitted.png
demo: $(STAMP)
	$(BIN)/rtref render scenes/whitted.toml -o whitted.png --stats

## test: set up, then run the whole test suite
test: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider

## bench: set up, then run the benchmark command
bench: $(STAMP)
	$(BIN)/rtref bench

## golden: regenerate the golden images in tests/golden/
golden: $(STAMP)
	$(BIN)/python -m tests.make_golden

clean:
	rm -rf $(VENV) build *.egg-info
