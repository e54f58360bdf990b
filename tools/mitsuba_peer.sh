#!/usr/bin/env bash
# tools/mitsuba_peer.sh: Mitsuba 3, the path tracer's peer in `raystack bench` (docs/benchmarks.md), in a
# Python venv of its own; nothing is installed outside it.
#
#   tools/mitsuba_peer.sh python        make the venv if needed, print its python (for bench --mitsuba)
#   tools/mitsuba_peer.sh bench [ARGS]  make the venv if needed, then build/release/raystack bench --mitsuba
#                                       VENV-PYTHON ARGS (RAYSTACK=path/to/raystack picks another binary)
#   tools/mitsuba_peer.sh render ARGS   tools/mitsuba_peer.py ARGS in the venv (its --help says what)
#
# The venv is $RAYSTACK_MITSUBA_VENV, default ~/.cache/raystack/mitsuba-VERSION, with mitsuba and numpy
# from PyPI. Mitsuba's llvm_ad_rgb variant loads libLLVM at run time; mitsuba_peer.py finds Debian's
# (libllvm15, installed with Mesa) when DRJIT_LIBLLVM_PATH is unset. The version is pinned to 3.6.4
# (RAYSTACK_MITSUBA_VERSION overrides it): the references were rendered with 3.9.1, but its Dr.Jit emits
# code that LLVM 15 cannot compile ("LLVM ERROR: Cannot select: ... fminimum"); 3.6.4 runs on LLVM 15 and
# renders the shared Cornell box to the same noise level (relMSE 0.0211 at 64x64, 16 spp).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mitsuba_version=${RAYSTACK_MITSUBA_VERSION:-3.6.4}
venv=${RAYSTACK_MITSUBA_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/raystack/mitsuba-$mitsuba_version}

if [[ $# -eq 0 ]]; then
    sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    exit 2
fi

make_venv() {
    if [[ -x $venv/bin/python ]] &&
        "$venv/bin/python" -c "import sys, mitsuba, numpy; sys.exit(mitsuba.__version__ != '$mitsuba_version')" 2>/dev/null; then
        return
    fi
    echo "tools/mitsuba_peer.sh: making $venv with mitsuba==$mitsuba_version and numpy from PyPI" >&2
    mkdir -p "$(dirname "$venv")"
    python3 -m venv "$venv" || {
        echo "tools/mitsuba_peer.sh: python3 -m venv failed (Debian: apt-get install python3-venv)" >&2
        exit 1
    }
    "$venv/bin/pip" install --quiet --disable-pip-version-check "mitsuba==$mitsuba_version" numpy >&2
}

command=$1
shift
case "$command" in
    python)
        make_venv
        echo "$venv/bin/python"
        ;;
    bench)
        make_venv
        exec "${RAYSTACK:-$root/build/release/raystack}" bench --mitsuba "$venv/bin/python" "$@"
        ;;
    render)
        make_venv
        exec "$venv/bin/python" "$root/tools/mitsuba_peer.py" "$@"
        ;;
    *)
        echo "tools/mitsuba_peer.sh: unknown command '$command' (python, bench, render)" >&2
        exit 2
        ;;
esac
