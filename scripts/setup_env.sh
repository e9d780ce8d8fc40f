#!/usr/bin/env bash
# Create .venv from Python 3.7.16 and install the exact pins of requirements.txt.
# Idempotent: an existing, complete environment is reused.
set -euo pipefail
cd "$(dirname "$0")/.."
PYENV_ROOT_DIR="$(pyenv root 2>/dev/null || echo "${PYENV_ROOT:-$HOME/.pyenv}")"
PY37="${THESIS_REPRO_PYTHON:-$PYENV_ROOT_DIR/versions/3.7.16/bin/python3.7}"
VENV=.venv
STAMP="$VENV/.installed-$(sha1sum requirements.txt setup.py | sha1sum | cut -c1-12)"

if [ -f "$STAMP" ]; then
  exit 0
fi
if [ ! -x "$PY37" ]; then
  echo "error: Python 3.7 is needed (TensorFlow 1.15 does not run on newer Pythons)." >&2
  echo "       Expected the interpreter at $PY37." >&2
  echo "       Install it (e.g. 'pyenv install 3.7.16') or set THESIS_REPRO_PYTHON to its path." >&2
  exit 1
fi
version=$("$PY37" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
if [ "$version" != "3.7" ]; then
  echo "error: $PY37 is Python $version; Python 3.7 is needed." >&2
  exit 1
fi
echo "Creating $VENV from $PY37 and installing requirements.txt ..."
rm -rf "$VENV"
"$PY37" -m venv "$VENV"
pip_install() {
  # This machine's pip config lists local mirrors that may be absent; drop those warnings.
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check "$@" 2>&1 \
    | { grep -v "is ignored: it is neither a file nor a directory" || true; }
  return "${PIPESTATUS[0]}"
}
pip_install --upgrade "pip<24" "setuptools<68" wheel
pip_install -r requirements.txt
pip_install --no-deps -e .
touch "$STAMP"
echo "Environment ready: $VENV"
