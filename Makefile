VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench clean system-deps

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test,fast]'
	touch $(STAMP)

# skia needs EGL/GL client libraries; install them when missing (CI runs as root).
system-deps:
	@if ! ldconfig -p | grep -q libEGL.so.1 || ! ldconfig -p | grep -q libGL.so.1; then \
		if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq libegl1 libgl1 >/dev/null; \
		else echo "please install libegl1 libgl1"; fi; fi

demo: system-deps $(STAMP)
	$(PY) -m skeletal.demo examples out

test: system-deps $(STAMP)
	$(PY) -m ruff check src tests bench
	$(PY) -m pytest

bench: system-deps $(STAMP)
	$(PY) bench/bench_bend.py

clean:
	rm -rf $(VENV) out
