#!/usr/bin/env bash
# Meet new releases on purpose: install the newest releases of everything the test
# command uses (ignoring requirements/ci.txt) into a temporary venv and run lint, type
# check and tests there. Not part of CI. When it passes, tools/lock.sh moves the lock;
# when it fails, it shows what the next lock refresh has to fix first.
#
#   tools/newest.sh            # the whole test command
#   tools/newest.sh tests/fuzzy  # extra arguments go to pytest
set -euo pipefail
cd "$(dirname "$0")/.."
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install --quiet --upgrade pip setuptools
"$tmp/venv/bin/pip" install --quiet --upgrade --upgrade-strategy eager -e ".[dev,test]"
echo "newest releases installed:"
"$tmp/venv/bin/pip" list --format=freeze \
    | grep -iE '^(mypy|ruff|numpy|numba|scipy|pytest|hypothesis|control|matplotlib|dash|scikit-fuzzy)=='
status=0
"$tmp/venv/bin/ruff" check . || status=1
"$tmp/venv/bin/mypy" || status=1
"$tmp/venv/bin/pytest" -q -p no:cacheprovider "$@" || status=1
if [[ $status -ne 0 ]]; then
    echo "newest releases: FAILED (see above); the lock stays where it is until this is fixed"
else
    echo "newest releases: passed; tools/lock.sh can move the lock"
fi
exit $status
