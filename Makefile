# `make demo` and `make test` do all set-up on a fresh machine (Linux with Python 3.13; 3.11 for Blender 4.5).
# BPY picks the Blender (bpy wheel) version: 5.3.1 by default, e.g. `make test BPY=4.5.17` for 4.5 LTS.
# Each bpy wheel takes one Python: 3.11 up to Blender 5.0, 3.13 from 5.1 (PYTHON=... overrides it).
DEFAULT_BPY := 5.3.1
BPY ?= $(DEFAULT_BPY)
PYTHON ?= $(if $(filter 4.% 5.0 5.0.%,$(BPY)),python3.11,python3.13)
VENV ?= $(if $(filter $(DEFAULT_BPY),$(BPY)),.venv,.venv-bpy$(BPY))
STAMP := $(VENV)/.installed
DEMO := out/demo
# LOADERS=1: also the loaders extra (torch, torchvision, ultralytics), and their tests must run, not skip
LOADERS ?=
# pyenv's python3.X shims answer only for selected versions: select the installed 3.13 and 3.11
ifneq ($(shell command -v pyenv),)
export PYENV_VERSION ?= $(shell pyenv versions --bare | grep -E '^3\.1[13]\.[0-9]+$$' | sort -rV | paste -sd:)
endif

.PHONY: install demo test sim2real clean

install: $(STAMP)
	@echo "blendgen is installed in $(VENV); activate it with: . $(VENV)/bin/activate"

$(STAMP): pyproject.toml Makefile
	$(PYTHON) -m venv --clear $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[test]' 'bpy==$(BPY)'
	# trackeval and ultralytics ask for opencv-python, whose cv2 would replace opencv-contrib-python-headless's
	$(VENV)/bin/pip install -q --no-deps 'trackeval==1.3.0'
	touch $@

$(VENV)/.installed-loaders: $(STAMP)
	$(VENV)/bin/pip install -q -e '.[test,loaders]' 'bpy==$(BPY)'
	$(VENV)/bin/pip install -q --no-deps 'ultralytics==8.4.190' 'ultralytics-thop==2.2.3'
	touch $@

demo: $(STAMP)
	$(VENV)/bin/blendgen render recipes/demo.yaml -o $(DEMO)
	$(VENV)/bin/blendgen stats $(DEMO)
	@echo "the demo dataset is in $(DEMO); activate the environment with: . $(VENV)/bin/activate"

test: $(STAMP) $(if $(LOADERS),$(VENV)/.installed-loaders)
	BLENDGEN_LOADERS=$(LOADERS) $(VENV)/bin/python -m pytest -q

# the sim-to-real benchmark (docs/sim2real.md) needs the loaders extra (torch, ultralytics): on 4.5 LTS's Python,
# make sim2real BPY=4.5.17 REAL=../shared/real_drones_dev [SIM2REAL_ARGS=--detector]
REAL ?= ../shared/real_drones_dev
sim2real: $(STAMP) $(VENV)/.installed-loaders
	$(VENV)/bin/python benchmarks/sim2real.py --real $(REAL) $(SIM2REAL_ARGS)

clean:
	rm -rf out .pytest_cache
