#!/usr/bin/env bash
# The canary: the newest releases that pyproject.toml's ranges allow, installed WITHOUT
# requirements.lock into a fresh venv, then the fast suite and a small reliability bench.
# It prints the versions it used first. A pass says the ranges may stay as they are (and the
# lock may move up: scripts/lock.sh); a failure says which new release broke what, before a
# user's fresh install finds it.
#
#     bash scripts/canary.sh                 # venv in a temporary folder, removed at the end
#     CANARY_VENV=/tmp/canary bash scripts/canary.sh    # keep the venv (faster reruns)
#     CANARY_LAYOUTS=10 bash scripts/canary.sh          # a larger bench (default 5: 20 episodes)
#     bash scripts/canary.sh --lowest        # the OLDEST releases the ranges allow (uv's lowest-direct):
#                                            # a lower bound that no longer passes shows here
set -euo pipefail
resolution="${1:-newest}"
[[ "$resolution" == "newest" || "$resolution" == "--lowest" ]] || { echo "usage: canary.sh [--lowest]" >&2; exit 2; }
cd "$(dirname "$0")/.."
export MUJOCO_GL=egl
if [[ -n "${CANARY_VENV:-}" ]]; then
    venv="$CANARY_VENV"
else
    scratch="$(mktemp -d)"
    trap 'rm -rf "$scratch"' EXIT
    venv="$scratch/venv"
fi
python3 -m venv "$venv"
if [[ "$resolution" == "--lowest" ]]; then
    # every direct dependency at the lowest release its range allows, the rest as they resolve
    "$venv/bin/pip" install -q uv
    "$venv/bin/uv" pip compile pyproject.toml --extra test --resolution lowest-direct --python-version 3.11 \
        --no-header --quiet --output-file "$venv/lowest.txt"
    "$venv/bin/pip" install -q -r "$venv/lowest.txt" && "$venv/bin/pip" install -q --no-deps -e .
else
    # --upgrade --upgrade-strategy eager: the newest release of every dependency the ranges allow,
    # not whatever an earlier install left in a kept venv.
    "$venv/bin/pip" install -q --upgrade --upgrade-strategy eager -e '.[test]'
fi
echo "canary: $("$venv/bin/python" -c "from teabot.versions import version_line; print(version_line())")"
"$venv/bin/python" -m pytest -m "not slow" -q -p no:cacheprovider
nice "$venv/bin/python" scripts/bench_reliability.py --layouts "${CANARY_LAYOUTS:-5}" --jobs 2 --require-tea 100
echo "canary: passed"
