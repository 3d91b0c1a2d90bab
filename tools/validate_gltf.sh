#!/usr/bin/env bash
# Validates glTF files with the Khronos glTF validator (npm package gltf-validator, pinned by
# tools/gltf_validator/package.json and package-lock.json, installed locally into
# tools/gltf_validator/node_modules with npm ci from the lock file, never globally):
#
#   tools/validate_gltf.sh [FILE.gltf ...]      (default: every scenes/*.gltf)
#   tools/validate_gltf.sh --install            only install the pinned validator (setup.sh runs this)
#
# The validator is (re)installed when it is missing or not the version the lock file pins.
# Exit status: 0 when no file has a validator error (or --install succeeded), 1 when one has.
# When node or npm is missing or the validator cannot be installed: 77 on a developer machine
# (ctest reports that as skipped, with the reason), 1 in CI (CI=true in the environment): there the
# validator is part of the suite and its absence is a failure, never a skip.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
here="$root/tools/gltf_validator"

unavailable() {
  echo "validate_gltf.sh: $1: cannot validate" >&2
  case "${CI:-}" in
    true|TRUE|True|1)
      echo "validate_gltf.sh: CI=true: a validator that cannot run is a failure (setup.sh installs it)" >&2
      exit 1 ;;
  esac
  exit 77
}

if ! command -v node > /dev/null; then
  unavailable "node is missing (Debian: apt-get install nodejs npm; setup.sh does it)"
fi
pinned=$(node -p "require('$here/package-lock.json').packages['node_modules/gltf-validator'].version")
installed=$(node -p "require('$here/node_modules/gltf-validator/package.json').version" 2> /dev/null || true)
if [ "$installed" != "$pinned" ]; then
  if ! command -v npm > /dev/null; then
    unavailable "npm is missing (Debian: apt-get install npm; setup.sh does it)"
  fi
  echo "validate_gltf.sh: installing gltf-validator $pinned into $here/node_modules (npm ci from the lock file)" >&2
  if ! (cd "$here" && npm ci --no-audit --no-fund --loglevel=error > /dev/null); then
    unavailable "npm ci failed in $here (no access to the package registry?)"
  fi
  installed=$(node -p "require('$here/node_modules/gltf-validator/package.json').version" 2> /dev/null || true)
  [ "$installed" = "$pinned" ] || unavailable "npm ci installed gltf-validator '$installed', the lock file pins $pinned"
fi

if [ "${1:-}" = --install ]; then
  echo "validate_gltf.sh: gltf-validator $installed installed in $here/node_modules"
  exit 0
fi
if [ $# -eq 0 ]; then
  set -- "$root"/scenes/*.gltf
fi
exec node "$here/validate.js" "$@"
