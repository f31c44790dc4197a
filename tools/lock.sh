#!/usr/bin/env bash
# Refresh requirements/ci.txt: the exact version of every package that the README's
# command 2 (and so CI) installs, transitive ones included, for every Python version
# pyproject.toml supports (a universal lock: entries carry markers where they differ).
#
#   tools/lock.sh            # re-resolve everything to the newest releases allowed
#   tools/lock.sh -P numpy   # move one package only (uv's --upgrade-package)
#
# The lock names packages and versions only: no index URL, no find-links, no paths.
# Run tools/newest.sh first to see whether the newest releases pass lint, types and tests.
set -euo pipefail
cd "$(dirname "$0")/.."
UV_VERSION="0.13.15"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install --quiet "uv==$UV_VERSION"
upgrade=(--upgrade)
if [[ "${1:-}" == "-P" ]]; then
    upgrade=(--upgrade-package "$2")
fi
"$tmp/venv/bin/uv" pip compile pyproject.toml requirements/build.in \
    --extra dev --extra test \
    --universal --python-version 3.11 \
    --no-emit-index-url --no-emit-find-links \
    --custom-compile-command "tools/lock.sh" \
    "${upgrade[@]}" \
    --output-file requirements/ci.txt
echo "wrote requirements/ci.txt ($(grep -c '==' requirements/ci.txt) pins)"
