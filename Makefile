# One-command set-up: `make demo` and `make test` create .venv, install, and run.
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
CONSTRAINTS := -c constraints.txt
STAMP := $(VENV)/.installed
TEST_ARGS ?=

.PHONY: install demo test bench clean

$(PY):
	python3 -m venv $(VENV)
	$(PIP) install -q --upgrade pip

$(STAMP): $(PY) pyproject.toml constraints.txt
	$(PIP) install -q $(CONSTRAINTS) -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

demo: install
	$(VENV)/bin/rfsg demo

test: install
	$(PY) -m pytest $(TEST_ARGS)

bench: install
	$(VENV)/bin/rfsg bench env
	$(VENV)/bin/rfsg bench model
	$(VENV)/bin/rfsg bench train

clean:
	rm -rf $(VENV) outputs .pytest_cache
