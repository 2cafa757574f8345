VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# Every pinned version of the extras below, resolved from pyproject.toml's ranges by `make lock`.
LOCK := requirements.lock
EXTRAS := test fast editor

.PHONY: demo test lint lock bench clean system-deps cjk-font

# The locked versions first, then the project itself without resolving again.
$(STAMP): pyproject.toml $(LOCK)
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r $(LOCK)
	$(PY) -m pip install -q --no-deps -e .
	touch $(STAMP)

# Regenerate the lock from pyproject.toml (run after changing dependencies). Versions
# already in the lock are kept while they satisfy the ranges; `make lock UPGRADE=1`
# moves every package to the newest version allowed.
lock:
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q 'uv>=0.5,<1'
	$(PY) -m uv pip compile pyproject.toml $(addprefix --extra ,$(EXTRAS)) --universal \
		--python-version 3.11 --no-header -q $(if $(UPGRADE),--upgrade) -o $(LOCK)

# skia needs EGL/GL client libraries; the PDF tests rasterise with pdftoppm
# (poppler-utils); the editor's browser tests and the animated-SVG tests drive
# Debian's chromium; SVG text is outlined in fonts fontconfig finds, and the tests
# compare it with resvg drawing DejaVu Sans (fonts-dejavu-core). Install what is
# missing (CI runs as root).
system-deps:
	@missing=""; \
	ldconfig -p | grep -q libEGL.so.1 || missing="$$missing libegl1"; \
	ldconfig -p | grep -q libGL.so.1 || missing="$$missing libgl1"; \
	command -v pdftoppm >/dev/null || missing="$$missing poppler-utils"; \
	command -v fc-match >/dev/null || missing="$$missing fontconfig"; \
	[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || missing="$$missing fonts-dejavu-core"; \
	command -v chromium >/dev/null || missing="$$missing chromium"; \
	if [ -n "$$missing" ]; then \
		if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq $$missing >/dev/null; \
		else echo "please install:$$missing"; fi; fi

demo: system-deps $(STAMP)
	$(PY) -m skeletal.demo examples out

# pytest runs on every core (pytest-xdist; idle workers take tests from busy ones).
test: system-deps $(STAMP)
	$(PY) -m ruff check src tests bench
	$(PY) -m mypy
	$(PY) -m pytest -n auto --dist worksteal

bench: system-deps $(STAMP)
	for b in bench/bench_*.py; do $(PY) $$b; done

clean:
	rm -rf $(VENV) out

# A whole CJK font from the stroke medians of the npm package hanzi-writer-data
# (Arphic Public Licence, copied next to the font), built in parallel processes.
CJK_DIR := build/cjk
HANZI_DATA := hanzi-writer-data@2.0.1
cjk-font: system-deps $(STAMP)
	@mkdir -p $(CJK_DIR)
	@test -d $(CJK_DIR)/node_modules/hanzi-writer-data || \
		npm install --silent --no-save --no-package-lock --prefix $(CJK_DIR) $(HANZI_DATA)
	$(VENV)/bin/skeletal font --hanzi $(CJK_DIR)/node_modules/hanzi-writer-data \
		-o $(CJK_DIR)/SkeletalHanzi.otf --design-out $(CJK_DIR)/SkeletalHanzi.json \
		--workers $$(nproc)
