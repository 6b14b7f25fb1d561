# `make demo` and `make test` do all set-up on a fresh machine (Python 3.11 on Linux).
# BPY picks the Blender (bpy wheel) version: 5.0.1 by default, e.g. `make test BPY=4.5.15` for 4.5 LTS.
PYTHON ?= python3.11
BPY ?= 5.0.1
VENV ?= $(if $(filter 5.0.1,$(BPY)),.venv,.venv-bpy$(BPY))
STAMP := $(VENV)/.installed
DEMO := out/demo

.PHONY: install demo test clean

install: $(STAMP)

$(STAMP): pyproject.toml Makefile
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[test]' 'bpy==$(BPY)'
	$(VENV)/bin/pip install -q --no-deps 'trackeval==1.0.0'
	touch $@

demo: $(STAMP)
	$(VENV)/bin/blendgen render recipes/demo.yaml -o $(DEMO)
	$(VENV)/bin/blendgen stats $(DEMO)

test: $(STAMP)
	$(VENV)/bin/python -m pytest -q

clean:
	rm -rf out .pytest_cache
