#!/usr/bin/env bash
# Regenerate requirements.lock: the exact version of every package, transitively, that
# `pip install -c requirements.lock -e '.[EXTRAS]'` installs (the README's commands and .ci/run),
# for the extras CI and the README install (test, ray, docs). Not for lerobot: it pulls PyTorch
# (several GB of CUDA wheels) into every install of the lock, and needs Python >= 3.12; install it
# without the lock (pip install -e '.[lerobot]', see pyproject.toml).
#
# uv's resolver (`uv pip compile`) reads the ranges in pyproject.toml and writes one lock for
# every platform (--universal: markers instead of a lock per machine), in seconds; uv is a
# single binary on PyPI, installed here into a throw-away venv. Run it after changing a range,
# then the test command and scripts/bench_reliability.py on the new set before committing.
#
#     bash scripts/lock.sh            # newest releases the ranges allow
#     bash scripts/lock.sh --upgrade-package mujoco    # (any uv pip compile option passes through)
set -euo pipefail
cd "$(dirname "$0")/.."
tools="$(mktemp -d)"
trap 'rm -rf "$tools"' EXIT
python3 -m venv "$tools" && "$tools/bin/pip" install -q uv
"$tools/bin/uv" pip compile pyproject.toml --extra ray --extra test --extra docs --universal --python-version 3.11 \
    --no-header --annotation-style line --output-file requirements.lock "$@"
sed -i '1i # Exact versions tested together: regenerate with scripts/lock.sh (never by hand).' requirements.lock
echo "wrote requirements.lock ($(grep -c '==' requirements.lock) packages)"
