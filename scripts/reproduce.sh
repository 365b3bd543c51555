#!/usr/bin/env bash
# Sets up (virtualenv + pmctl built from source) and reproduces the dissertation's
# simulations: figures and REPORT.md in ${1:-out/reproduction}.
set -euo pipefail
out="${1:-out/reproduction}"
case "$out" in /*) ;; *) out="$PWD/$out" ;; esac
. "$(dirname "$0")/env.sh"
pmctl reproduce --out "$out"
echo "report: $out/REPORT.md"
