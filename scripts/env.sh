# Shared by scripts/reproduce.sh and scripts/test.sh: a project virtualenv in .venv
# with the pmctl package built from this checkout. Sourced, not executed; extra pip
# packages in $EXTRA_PIP (space-separated).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
# shellcheck disable=SC1091
. .venv/bin/activate
python -m pip install --quiet --upgrade pip
# shellcheck disable=SC2086
python -m pip install --quiet "./crates/pm-py[plot]" ${EXTRA_PIP:-}
