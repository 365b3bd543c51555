#!/usr/bin/env bash
# Sets up and runs every test: Rust (unit, integration, doc, formatting, lints, the
# no_std / no-panic checks) and Python (pytest against the freshly built package).
set -euo pipefail
EXTRA_PIP="pytest mypy numba"
. "$(dirname "$0")/env.sh"
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo test"
cargo test --workspace --exclude pm-py  # pm-py is an extension module: tested by pytest
if [ -x .ci/realtime-checks.sh ]; then
    echo "== real-time checks"
    .ci/realtime-checks.sh
fi
echo "== pytest"
python -m pytest -q crates/pm-py/tests benches/python
