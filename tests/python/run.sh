#!/usr/bin/env bash
# Independent-reader checks of a tracksim MCAP recording (packages pinned in requirements.txt):
# the Python `mcap` and `mcap-protobuf-support` readers (check_mcap.py), or with --rerun first,
# Rerun's MCAP importer and .rrd reader (check_rerun.py).
#
#   tests/python/run.sh RUN.mcap [check_mcap.py options, e.g. --expect-status interrupted]
#   tests/python/run.sh --rerun RUN.mcap [check_rerun.py options, e.g. --rrd OUT.rrd]
#   tests/python/run.sh check_k8s.py deploy/k8s/sweep-job.yaml    (another script of this folder)
#
# Creates (once) a virtual environment under target/py-venv from the package index and reuses it
# while requirements.txt is unchanged. Needs python3 with the venv module.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${TRACKSIM_PY_VENV:-$root/target/py-venv}"
req="$here/requirements.txt"

check="$here/check_mcap.py"
if [ "${1:-}" = "--rerun" ]; then
    check="$here/check_rerun.py"
    shift
fi
if [ $# -lt 1 ]; then
    echo "usage: $0 [--rerun] RUN.mcap [--expect-status complete|interrupted] [--json]" >&2
    exit 2
fi
if ! command -v python3 >/dev/null; then
    echo "$0: python3 not found" >&2
    exit 2
fi

stamp="$venv/.tracksim-requirements"
# Tests run in parallel: one of them builds the venv while the others wait for it.
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9
if [ ! -x "$venv/bin/python" ] || ! cmp -s "$req" "$stamp"; then
    rm -rf "$venv"
    python3 -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip >&2
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req" >&2
    cp "$req" "$stamp"
fi
flock -u 9
case "$1" in
    *.py) check="$here/$1"; shift ;;
esac
exec "$venv/bin/python" "$check" "$@"
