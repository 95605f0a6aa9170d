#!/usr/bin/env bash
# Regenerates crates/asp/tests/data/ with the real clingo 5.8.3 (PyPI) in tools/.venv-clingo.
# Usage: tools/asp_fixtures.sh [--seed N] [--programs N] [--malformed N] [--fact-sets N]
set -euo pipefail
cd "$(dirname "$0")/.."
venv=tools/.venv-clingo
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -c 'import clingo, sys; sys.exit(clingo.__version__ != "5.8.3")' 2>/dev/null \
  || "$venv/bin/pip" install --quiet clingo==5.8.3
exec "$venv/bin/python" tools/asp_fixtures.py "$@"
