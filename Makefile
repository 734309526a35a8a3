# pptutor — the course's commands. `make book` and `make test` are the two that matter.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
JOBS ?= 2

.PHONY: venv book book-html test test-unit test-notebooks test-portable test-fuzz lab exercises bench grade clean

# (Re)create the virtualenv when it is missing or older than environment.txt.
$(STAMP): environment.txt pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r environment.txt
	$(PY) -m pptutor.book.lab --install-settings
	touch $(STAMP)

venv: $(STAMP)

## make book: execute every chapter (stored outputs refreshed), then build book/_build/html
book: $(STAMP)
	$(PY) -m pptutor execute chapters
	$(PY) -m pptutor book

## build the static book from the stored outputs only (no execution)
book-html: $(STAMP)
	$(PY) -m pptutor book

## make test: library + grader + book tests, then strict nbval over chapters/ and solutions/
## under a non-default set of math kernels (older OpenBLAS core, numpy and torch narrowed), so every
## run proves the stored outputs portable to other CPUs
test: $(STAMP) book-html test-unit test-notebooks

test-unit: $(STAMP)
	$(PY) -m pytest -q -n $(JOBS) --dist loadfile tests

test-notebooks: $(STAMP)
	$(PY) -m pptutor portable --ci --jobs $(JOBS) chapters solutions

## make test-fuzz: the full sweep of tests/test_api_fuzz.py (every bad-value mutation of every public
## callable; make test runs a seeded sample), then the outcome table of build/fuzz/
test-fuzz: $(STAMP)
	rm -rf build/fuzz
	PPTUTOR_FUZZ=full $(PY) -m pytest -q -n $(JOBS) tests/test_api_fuzz.py; status=$$?; \
		$(PY) tests/fuzz_engine.py report build/fuzz; exit $$status

## strict nbval once per math-kernel configuration this CPU supports (python -m pptutor portable --list)
test-portable: $(STAMP)
	$(PY) -m pptutor portable --jobs $(JOBS) chapters solutions

## make lab: JupyterLab on 127.0.0.1 with a token, for root and normal users, with the course's offline
## settings (no news, no update check, no PyPI lookups); e.g. make lab LAB_ARGS="--no-browser --port 8890"
LAB_ARGS ?=
lab: $(STAMP)
	$(PY) -m pptutor.book.lab $(LAB_ARGS)

exercises: $(STAMP)
	$(PY) -m pptutor exercises

## grade submissions, each notebook in its own sandbox (bubblewrap): make grade SUBMISSIONS=path [LAYOUT=folders]
## reports grades.json/.csv, LMS table grades-lms.csv; grades.sqlite skips unchanged notebooks next time
SUBMISSIONS ?= exercises
LAYOUT ?= files
grade: $(STAMP)
	$(PY) -m pptutor grade $(SUBMISSIONS) --layout $(LAYOUT) --jobs $(JOBS) --json grades.json --csv grades.csv \
		--grades-csv grades-lms.csv --results grades.sqlite

bench: $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf book/_build book/chapters book/_toc.yml
