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
# A third venv with habitat-lab's real dataset code, for the test that loads every shipped episode file
# in habitat-lab's own reader: habitat-lab pins numpy 1.26.4 and gym 0.23 (constraints-habitat.txt).
VENV_HABITAT ?= .venv-habitat
PY_HABITAT := $(VENV_HABITAT)/bin/python
STAMP_HABITAT := $(VENV_HABITAT)/.installed
HABITAT_DEPS := numpy numpy-quaternion attrs gym hydra-core omegaconf numba tqdm pillow imageio \
	opencv-python-headless pytest pytest-timeout
HABITAT_TEST_ARGS ?= tests/envs/habitat/test_habitat_lab_reader.py

.PHONY: install install-yolo install-habitat demo test bench results clean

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

$(PY_HABITAT):
	python3 -m venv $(VENV_HABITAT)

$(STAMP_HABITAT): $(PY_HABITAT) constraints-habitat.txt
	$(PY_HABITAT) -m pip install -q --no-deps -c constraints-habitat.txt habitat-lab
	$(PY_HABITAT) -m pip install -q --no-warn-conflicts -c constraints-habitat.txt $(HABITAT_DEPS)
	touch $(STAMP_HABITAT)

install-habitat: $(STAMP_HABITAT)

demo: install
	$(VENV)/bin/rfsg demo

test: install install-yolo install-habitat
	$(PY) -m pytest $(TEST_ARGS)
	$(PY_YOLO) -m pytest -m yolo $(YOLO_TEST_ARGS)
	RFSG_HABITAT_LAB=1 RFSG_MAIN_PYTHON=$(abspath $(PY)) $(PY_HABITAT) -m pytest -m habitat_lab $(HABITAT_TEST_ARGS)

bench: install
	$(VENV)/bin/rfsg bench env
	$(VENV)/bin/rfsg bench model
	$(VENV)/bin/rfsg bench train

clean:
	rm -rf $(VENV) $(VENV_YOLO) $(VENV_HABITAT) outputs .pytest_cache

# docs/results.md: the smoke-scale reference runs (configs/results/) and their evaluation.
# `make results` trains the FiLM baseline, exports its goal stream as the node encoder, fine-tunes
# RFSG from it, and evaluates both and the reference agents on val, test and test_unseen.
RESULTS ?= outputs/results
results: install
	$(VENV)/bin/rfsg train --config configs/results/baseline_64.yaml
	$(VENV)/bin/rfsg encoder export --from-checkpoint runs/baseline_64/ckpt/latest.pt --out runs/baseline_64/node_encoder.pt
	$(VENV)/bin/rfsg train --config configs/results/rfsg_64.yaml --init-from runs/baseline_64/ckpt/latest.pt
	for split in val test test_unseen; do \
	  $(VENV)/bin/rfsg eval --checkpoint runs/baseline_64/ckpt/latest.pt --split $$split --num-envs 2 --json $(RESULTS)/film_$$split.json --out $(RESULTS)/film_$$split; \
	  $(VENV)/bin/rfsg eval --checkpoint runs/rfsg_64/ckpt/latest.pt --split $$split --num-envs 2 --json $(RESULTS)/rfsg_$$split.json --out $(RESULTS)/rfsg_$$split; \
	  for agent in random oracle; do \
	    $(VENV)/bin/rfsg eval --agent $$agent --config configs/results/baseline_64.yaml --split $$split --num-envs 2 --json $(RESULTS)/$${agent}_$$split.json --out $(RESULTS)/$${agent}_$$split; \
	  done; \
	done
	$(PY) benchmarks/results_table.py $(RESULTS) > $(RESULTS)/table.md
	cat $(RESULTS)/table.md
