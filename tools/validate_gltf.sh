#!/usr/bin/env bash
# Validates glTF files with the Khronos glTF validator (npm package gltf-validator, pinned by
# tools/gltf_validator/package.json and package-lock.json, installed locally into
# tools/gltf_validator/node_modules, never globally):
#
#   tools/validate_gltf.sh [FILE.gltf ...]      (default: every scenes/*.gltf)
#
# Exit status: 0 when no file has a validator error, 1 when one has, 77 when node or npm is
# missing or the validator cannot be installed (ctest reports that as skipped).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
here="$root/tools/gltf_validator"

if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  echo "validate_gltf.sh: node and npm are needed (Debian: apt-get install nodejs npm; setup.sh does it)" >&2
  exit 77
fi
if [ ! -f "$here/node_modules/gltf-validator/package.json" ]; then
  echo "validate_gltf.sh: installing gltf-validator into $here/node_modules (npm ci)" >&2
  if ! (cd "$here" && npm ci --no-audit --no-fund --loglevel=error > /dev/null); then
    echo "validate_gltf.sh: npm ci failed (no registry access?): cannot validate" >&2
    exit 77
  fi
fi

if [ $# -eq 0 ]; then
  set -- "$root"/scenes/*.gltf
fi
exec node "$here/validate.js" "$@"
