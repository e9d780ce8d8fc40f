#!/usr/bin/env bash
# Create .venv-authors: the pinned environment that runs the C-SWM authors' code
# (scripts/authors_cswm_requirements.txt), separate from the project's TF 1.15 .venv.
# Idempotent: an existing, complete environment is reused.
set -euo pipefail
cd "$(dirname "$0")/.."
PY3="${AUTHORS_CSWM_PYTHON:-python3}"
# torch's CPU wheels (the `+cpu` version pinned) come from PyTorch's own index, not PyPI;
# set AUTHORS_CSWM_TORCH_INDEX to a mirror, or to "" where pip is configured to find them.
TORCH_INDEX="${AUTHORS_CSWM_TORCH_INDEX-https://download.pytorch.org/whl/cpu}"
VENV=.venv-authors
REQUIREMENTS=scripts/authors_cswm_requirements.txt
STAMP="$VENV/.installed-$(sha1sum "$REQUIREMENTS" | cut -c1-12)"

if [ -f "$STAMP" ]; then
  exit 0
fi
if ! command -v "$PY3" >/dev/null; then
  echo "error: no $PY3 on PATH; set AUTHORS_CSWM_PYTHON to a Python 3.9 or newer." >&2
  exit 1
fi
echo "Creating $VENV from $("$PY3" --version 2>&1) and installing $REQUIREMENTS ..."
rm -rf "$VENV"
"$PY3" -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check \
  ${TORCH_INDEX:+--extra-index-url "$TORCH_INDEX"} -r "$REQUIREMENTS" 2>&1 \
  | { grep -v "is ignored: it is neither a file nor a directory" || true; }
test "${PIPESTATUS[0]}" -eq 0
touch "$STAMP"
echo "Environment ready: $VENV"
