# One-command set-up: `make demo` and `make test` create .venv, install, and run.
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
CONSTRAINTS := -c constraints.txt
STAMP := $(VENV)/.installed
TEST_ARGS ?=
# A second venv for the tests marked `yolo`: ultralytics needs torchvision, and no torchvision imports
# beside the main venv's torch 2.13.0 CPU build (docs/detection.md, "Packaging").
VENV_YOLO ?= .venv-yolo
PY_YOLO := $(VENV_YOLO)/bin/python
STAMP_YOLO := $(VENV_YOLO)/.installed
YOLO_TEST_ARGS ?= tests/detect

.PHONY: install install-yolo demo test bench clean

$(PY):
	python3 -m venv $(VENV)
	$(PIP) install -q --upgrade pip

$(STAMP): $(PY) pyproject.toml constraints.txt
	$(PIP) install -q $(CONSTRAINTS) -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

$(PY_YOLO):
	python3 -m venv $(VENV_YOLO)

$(STAMP_YOLO): $(PY_YOLO) pyproject.toml constraints-yolo.txt
	$(PY_YOLO) -m pip install -q -c constraints-yolo.txt -e '.[dev,yolo]'
	@# triton (GPU kernels for torch.compile) bundles an LLVM that segfaults beside MiniWorld's Mesa llvmpipe.
	$(PY_YOLO) -m pip uninstall -q -y triton
	touch $(STAMP_YOLO)

install-yolo: $(STAMP_YOLO)

demo: install
	$(VENV)/bin/rfsg demo

test: install install-yolo
	$(PY) -m pytest $(TEST_ARGS)
	$(PY_YOLO) -m pytest -m yolo $(YOLO_TEST_ARGS)

bench: install
	$(VENV)/bin/rfsg bench env
	$(VENV)/bin/rfsg bench model
	$(VENV)/bin/rfsg bench train

clean:
	rm -rf $(VENV) $(VENV_YOLO) outputs .pytest_cache
