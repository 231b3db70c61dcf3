#!/usr/bin/env bash
# The test command: install what the tests need, then run them (extra arguments go to pytest).
#   - the package with its test extras (resvg-py, rlottie-python, python-lottie, hypothesis, ...) and
#     its docs extras (mkdocs, mkdocs-material, mkdocstrings: tests/test_docs.py builds the site),
#   - Debian's chromium, which runs lottie-web and the SMIL animations in the player tests (and
#     Node.js with npm, if the machine has none), and espeak-ng, which speaks the voice tests' words,
#   - lottie-web, dotlottie-web, playwright-core and the Lottie spec schema from npm, pinned by
#     tests/js/package-lock.json.
# Safe to repeat: every step is skipped or quick when already done.
set -euo pipefail
cd "$(dirname "$0")/.."
export PIP_DISABLE_PIP_VERSION_CHECK=1 DEBIAN_FRONTEND=noninteractive

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null 2>&1; then sudo "$@"; else
    echo "scripts/test.sh: '$*' needs root; install Debian's chromium first" >&2; exit 1; fi
}
missing=""
command -v chromium >/dev/null 2>&1 || missing="$missing chromium"
command -v npm >/dev/null 2>&1 || missing="$missing nodejs npm"
command -v espeak-ng >/dev/null 2>&1 || missing="$missing espeak-ng"
if [ -n "$missing" ]; then
  as_root apt-get update -qq
  # shellcheck disable=SC2086
  as_root apt-get install -y -qq --no-install-recommends $missing >/dev/null
fi
python3 -m pip install -q -e '.[test,docs]'
if [ ! -d tests/js/node_modules ] || [ tests/js/package-lock.json -nt tests/js/node_modules ]; then
  (cd tests/js && npm ci --no-audit --no-fund --loglevel=error)
fi

# pytest's exit code 5 ("no tests ran") is a failure too.
set +e
python3 -m pytest -q "$@"
status=$?
set -e
if [ "$status" -eq 5 ]; then
  echo "scripts/test.sh: pytest collected no tests" >&2
  exit 1
fi
exit "$status"
