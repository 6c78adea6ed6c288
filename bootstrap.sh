#!/usr/bin/env bash
# quad-bench bootstrap: one command from a fresh clone to a working workspace.
#
#   ./bootstrap.sh setup              create .venv, install requirements.lock and this checkout's
#                                     packages (editable), colcon build
#   ./bootstrap.sh test [PYTEST ARGS] setup (and, as root, the PostgreSQL server binaries of
#                                     the shared-study test), then python -m pytest
#   ./bootstrap.sh benchmark [ARGS]   setup, then ros2 run quad_eval benchmark ARGS
#
# Idempotent: requirements.lock is installed only when it changed since the last install
# (stamp in .venv/), the packages' path file is rewritten only when it differs, and ros2_ws is
# rebuilt only when a package's metadata or config changed (stamp in ros2_ws/install/).
# Environment: PYTHON=/path/to/python3.11 overrides the search.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="$ROOT/.venv"
LOCK="$ROOT/requirements.lock"
WS="$ROOT/ros2_ws"
REQ_STAMP="$VENV/.requirements.sha256"
BUILD_STAMP="$WS/install/.bootstrap-build.sha256"

log() { printf '[bootstrap] %s\n' "$*" >&2; }
die() { printf '[bootstrap] ERROR: %s\n' "$*" >&2; exit 1; }

usage() {
    sed -n '2,8s/^# \{0,1\}//p' "${BASH_SOURCE[0]}" >&2
    exit 2
}

is_py311() { "$1" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; }

find_python() {
    local cand
    if [ -n "${PYTHON:-}" ]; then
        is_py311 "$PYTHON" || die "PYTHON=$PYTHON is not a working Python 3.11 interpreter"
        command -v "$PYTHON"
        return 0
    fi
    for cand in python3.11 python3; do
        if command -v "$cand" >/dev/null 2>&1 && is_py311 "$cand"; then
            command -v "$cand"
            return 0
        fi
    done
    die "Python 3.11 not found on PATH. Install it (Debian 12: apt-get install python3.11 \
python3.11-venv; Ubuntu 24.04: the deadsnakes PPA) or set PYTHON=/path/to/python3.11."
}

ensure_venv() {
    if [ -x "$VENV/bin/python" ]; then
        # The ros_wheels_bootstrapper .pth re-execs python; a broken venv fails here too.
        is_py311 "$VENV/bin/python" || die "$VENV exists but is not a working Python 3.11 \
venv; remove it (rm -rf .venv) and run ./bootstrap.sh setup again."
        return 0
    fi
    local py
    py="$(find_python)"
    log "creating virtual environment .venv with $py"
    if ! "$py" -m venv "$VENV"; then
        rm -rf "$VENV"
        if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
            log "python3.11 -m venv failed; installing python3.11-venv with apt-get"
            DEBIAN_FRONTEND=noninteractive apt-get update -qq
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3.11-venv
            "$py" -m venv "$VENV" || { rm -rf "$VENV"; die "could not create $VENV"; }
        else
            die "'$py -m venv' failed. Install the venv module (sudo apt-get install \
python3.11-venv) and run ./bootstrap.sh setup again."
        fi
    fi
    rm -f "$REQ_STAMP"
}

ensure_requirements() {
    [ -f "$LOCK" ] || die "requirements.lock not found in $ROOT"
    local want
    want="$(cat "$LOCK" <("$VENV/bin/python" -VV) | sha256sum | cut -d' ' -f1)"
    if [ -f "$REQ_STAMP" ] && [ "$(cat "$REQ_STAMP")" = "$want" ]; then
        log "python requirements up to date (requirements.lock unchanged)"
        return 0
    fi
    log "installing requirements.lock into .venv (changed or not yet installed; first time: minutes)"
    rm -f "$REQ_STAMP"
    PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1 \
        "$VENV/bin/python" -m pip install --quiet -r "$LOCK" \
        || die "pip install -r requirements.lock failed (see the pip output above)"
    echo "$want" > "$REQ_STAMP"
}

# The project's own Python packages, installed editable into .venv: quad_sim, quad_gc, quad_rl,
# quad_eval (ros2_ws/src/<pkg>/<pkg>), training/ and the repo root's bench/ and tests/oracle (the
# eager-torch oracle the benchmarks compare against). So `python training/train_rl.py`,
# `python bench/<x>.py` and any `python -m ...` import them with no sys.path edit or PYTHONPATH.
#
# How: a path file, .venv/lib/python3.11/site-packages/quad_bench.pth, that appends the repo root
# and ros2_ws/src/<pkg> to sys.path at start-up (through quad_bench_paths.py next to it) -- what
# an editable install is (setuptools' editable wheels use a .pth and a finder module too), but
# not `pip install -e ros2_ws/src/<pkg>`, whose wheels would add each package's console scripts
# (evaluate, benchmark, analyze, sim_node, ...) to .venv/bin, and so to every activated shell's
# PATH; ROS executables belong in ros2_ws/install/<pkg>/lib/<pkg>, where colcon puts them and
# `ros2 run` looks for them.
#
# colcon build --symlink-install still works unchanged and does not conflict: its install space
# adds ros2_ws/build/<pkg> to PYTHONPATH (ahead of site-packages), and build/<pkg>/<pkg> is a
# symlink to the same ros2_ws/src/<pkg>/<pkg> sources; its egg-info there is what the console
# scripts in install/<pkg>/lib/<pkg>/ read their entry points from.
#
# The checkout is $QUAD_BENCH_ROOT when set (env.sh exports it, and the test suite sets it for
# the processes it starts), else the one that ran this setup: a git worktree that shares another
# checkout's .venv then still imports its own sources. Such a borrowed .venv (a symlink to
# another checkout's) is left as it is: its default checkout stays its owner's.
ensure_source_paths() {
    local out
    if [ "$(readlink -f "$VENV")" != "$(readlink -f "$ROOT")/.venv" ]; then
        log "NOTE: .venv is $(readlink -f "$VENV"), another checkout's; not changing its package \
paths (source env.sh here: QUAD_BENCH_ROOT then selects this checkout)"
        return 0
    fi
    # Writes quad_bench_paths.py (the finder: which checkout, which packages) and quad_bench.pth
    # (`import quad_bench_paths; quad_bench_paths.install()`, run by `site` at every start-up)
    # into .venv's site-packages, each only when its content would change.
    out="$(cd / && "$VENV/bin/python" - "$ROOT" "$WS"/src/*/setup.py <<'EOF'
import os, sys, sysconfig

root = sys.argv[1]
pkgs = tuple(sorted(os.path.basename(os.path.dirname(p)) for p in sys.argv[2:]))
site = sysconfig.get_paths()["purelib"]
finder = f'''"""Written by quad-bench's bootstrap.sh (ensure_source_paths); do not edit.

The editable install of a quad-bench checkout: appends its repo root (training, bench,
tests.oracle) and ros2_ws/src/<pkg> (the ROS packages' sources) to sys.path. The checkout is
$QUAD_BENCH_ROOT when set (env.sh sets it), else the one that ran the set-up.
"""

import os
import sys

DEFAULT_ROOT = {root!r}
PACKAGES = {pkgs!r}


def install():
    root = os.environ.get("QUAD_BENCH_ROOT") or DEFAULT_ROOT
    for path in [root] + [os.path.join(root, "ros2_ws", "src", pkg) for pkg in PACKAGES]:
        if path not in sys.path:
            sys.path.append(path)
'''
files = {"quad_bench_paths.py": finder,
         "quad_bench.pth": "import quad_bench_paths; quad_bench_paths.install()\n"}
changed = []
for name, text in files.items():
    path = os.path.join(site, name)
    try:
        with open(path) as f:
            same = f.read() == text
    except FileNotFoundError:
        same = False
    if not same:
        with open(path + ".tmp", "w") as f:
            f.write(text)
        os.replace(path + ".tmp", path)
        changed.append(name)
print(("wrote " + " and ".join(changed) if changed else "unchanged") + " in " + site)
EOF
)" || die "could not install the project packages into $VENV"
    case "$out" in
        unchanged*) log "project packages installed (editable; ${out#unchanged in })"; return 0 ;;
    esac
    log "installed the project packages into .venv, editable (${out})"
    # From / and without QUAD_BENCH_ROOT / PYTHONPATH: only the path file can make them found.
    (cd / && env -u QUAD_BENCH_ROOT -u PYTHONPATH "$VENV/bin/python" -c '
import importlib.util as u
missing = [m for m in ("training", "quad_sim", "quad_gc", "quad_rl", "quad_eval")
           if u.find_spec(m) is None]
raise SystemExit(f"not importable: {missing}" if missing else 0)') \
        || die "the project packages are not importable from .venv after installing them"
}

# Hash of what colcon turns into the install space: package metadata, resource markers and
# config/ trees (with --symlink-install, Python sources are linked, so edits need no rebuild),
# plus the interpreter the console scripts are bound to and the build mode.
workspace_hash() {
    local mode="$1"
    (
        cd "$WS/src"
        echo "mode=$mode root=$ROOT python=$(readlink -f "$VENV/bin/python")"
        echo "requirements=$(cat "$REQ_STAMP" 2>/dev/null || true)"
        if [ "$mode" = symlink ]; then
            find . -name build -prune -o -name install -prune -o -name log -prune \
                -o -name __pycache__ -prune -o -type f \( -name package.xml -o -name setup.py \
                -o -name setup.cfg -o -name COLCON_IGNORE -o -path '*/resource/*' \
                -o -path '*/config/*' \) -print
        else
            find . -name __pycache__ -prune -o -type f ! -name '*.pyc' -print
        fi | LC_ALL=C sort | tr '\n' '\0' | xargs -0 -r sha256sum
    ) | sha256sum | cut -d' ' -f1
}

colcon_build() {
    # A clean environment for colcon: no underlay from a previously sourced env.sh.
    (cd "$WS" && env -u AMENT_PREFIX_PATH -u COLCON_PREFIX_PATH -u CMAKE_PREFIX_PATH \
        PATH="$VENV/bin:$PATH" "$VENV/bin/colcon" build "$@")
}

ensure_workspace() {
    [ -d "$WS/src" ] || die "ros2_ws/src not found in $ROOT"
    local mode=symlink want
    if [ -f "$BUILD_STAMP" ]; then
        mode="$(sed -n 's/^mode=//p' "$BUILD_STAMP")"
        [ -n "$mode" ] || mode=symlink
    fi
    want="$(workspace_hash "$mode")"
    if [ -f "$BUILD_STAMP" ] && [ "$(sed -n 's/^hash=//p' "$BUILD_STAMP")" = "$want" ]; then
        log "ros2_ws up to date (no package.xml/setup.py/setup.cfg/config changes)"
        return 0
    fi
    rm -f "$BUILD_STAMP"
    log "building ros2_ws with colcon (--symlink-install)"
    mode=symlink
    if ! colcon_build --symlink-install; then
        log "colcon build --symlink-install failed; retrying with a clean, plain (copying) build"
        rm -rf "$WS/build" "$WS/install"
        mode=copy
        colcon_build || die "colcon build failed (logs in ros2_ws/log/latest_build)"
        log "NOTE: plain install: ros2_ws is rebuilt whenever any source file changes"
    fi
    printf 'mode=%s\nhash=%s\n' "$mode" "$(workspace_hash "$mode")" > "$BUILD_STAMP"
}

setup() {
    # One setup at a time per checkout (concurrent pip installs or colcon builds corrupt).
    if command -v flock >/dev/null 2>&1; then
        exec 9>"$ROOT/.bootstrap.lock"
        flock -n 9 || { log "waiting for another ./bootstrap.sh in this checkout"; flock 9; }
    fi
    ensure_venv
    ensure_requirements
    ensure_source_paths
    ensure_workspace
    if command -v flock >/dev/null 2>&1; then exec 9>&-; fi
    log "setup complete; 'source env.sh' to use the workspace in a shell"
}

# The PostgreSQL server binaries of tests/training/test_tune_gc_postgres.py (the test starts its
# own cluster in a temporary folder on a loopback port): Debian's package, installed once when
# running as root with apt-get; otherwise that one test is skipped with its reason.
ensure_test_services() {
    if command -v initdb >/dev/null 2>&1 || ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1; then
        return 0
    fi
    if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
        log "installing Debian's postgresql package (for the shared-study tuning test)"
        DEBIAN_FRONTEND=noninteractive apt-get update -qq >/dev/null \
            && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
                postgresql >/dev/null \
            || log "WARNING: could not install postgresql; its test will be skipped"
    else
        log "no PostgreSQL server and no root apt-get: the shared-study tuning test is skipped"
    fi
}

cmd="${1:-}"
if [ $# -gt 0 ]; then shift; fi
case "$cmd" in
    setup)
        [ $# -eq 0 ] || die "'setup' takes no arguments"
        setup
        ;;
    test)
        setup
        ensure_test_services
        # shellcheck source=env.sh
        source "$ROOT/env.sh"
        cd "$ROOT"
        rc=0
        python -m pytest "$@" || rc=$?
        if [ "$rc" -eq 5 ]; then
            log "ERROR: pytest collected no tests (exit code 5); that counts as a failure"
        fi
        exit "$rc"
        ;;
    benchmark)
        setup
        # shellcheck source=env.sh
        source "$ROOT/env.sh"
        exec ros2 run quad_eval benchmark "$@"
        ;;
    -h | --help | help) usage ;;
    "") usage ;;
    *) log "unknown command '$cmd'"; usage ;;
esac
