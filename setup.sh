#!/usr/bin/env bash
# luz set-up on Debian 12, in one command (idempotent, quick when nothing changed):
#
#   ./setup.sh           install missing Debian packages, build (CMake + Ninja, Release) and render
#                        the default scene to out/cornell_box.exr and out/cornell_box.png
#   ./setup.sh --test    the same set-up, then the whole test suite with ctest, the Khronos glTF
#                        validator over scenes/*.gltf (tools/validate_gltf.sh), then the suite
#                        again in an AddressSanitizer + UndefinedBehaviorSanitizer build (all but
#                        the path-traced accuracy anchors and nine slow end-to-end tests, named
#                        below, which the first pass ran)
#
# The set-up installs the Debian packages below (Xvfb and xauth for the window tests, Node.js for
# the validator) and the glTF validator itself, pinned by tools/gltf_validator/package-lock.json
# (npm ci into tools/gltf_validator/node_modules). With CI=true (.ci/run) nothing the suite needs
# may be missing: a tool that is absent or a validator that cannot be installed fails the set-up.
#
# Environment: BUILD_DIR (default build), LUZ_SKIP_INSTALL=1 to skip the Debian package step,
# LUZ_SKIP_SANITIZERS=1 to skip the sanitizer pass of --test.
set -euo pipefail
cd "$(dirname "$0")"

mode=render
case "${1:-}" in
  "" ) ;;
  --test|test ) mode=test ;;
  -h|--help ) sed -n '2,14p' "$0"; exit 0 ;;
  * ) echo "setup.sh: unknown argument '$1' (use --test or nothing)" >&2; exit 2 ;;
esac

BUILD_DIR=${BUILD_DIR:-build}
PACKAGES=(
  cmake ninja-build g++ pkg-config python3
  libvulkan-dev vulkan-validationlayers vulkan-validationlayers-dev mesa-vulkan-drivers vulkan-tools
  glslang-tools libglm-dev libtinygltf-dev nlohmann-json3-dev libstb-dev libopenexr-dev libtbb-dev
  libgtest-dev libembree-dev
  libglfw3-dev libimgui-dev xvfb xauth
)

install_packages() {
  [ "${LUZ_SKIP_INSTALL:-0}" = 1 ] && return 0
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  # The Khronos glTF validator (tools/validate_gltf.sh, run by --test) needs Node.js: Debian's
  # nodejs and npm, only where the machine has no node / npm at all (a Node.js installed another
  # way is used as it is, never replaced).
  command -v node > /dev/null || missing+=(nodejs)
  command -v npm > /dev/null || missing+=(npm)
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "setup.sh: installing ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

install_packages

in_ci=0
case "${CI:-}" in true|TRUE|True|1) in_ci=1 ;; esac

# In CI every tool the suite runs must be here (on a developer machine the tests that need a
# missing one skip, saying which).
if [ "$in_ci" = 1 ]; then
  absent=()
  for tool in xvfb-run Xvfb xauth node npm glslangValidator; do
    command -v "$tool" > /dev/null || absent+=("$tool")
  done
  if [ ${#absent[@]} -gt 0 ]; then
    echo "setup.sh: CI=true but ${absent[*]} missing (packages xvfb, xauth, nodejs, npm, glslang-tools)" >&2
    exit 1
  fi
fi

# The Khronos glTF validator at the version the lock file pins (quick when it is already there).
if ! tools/validate_gltf.sh --install; then
  if [ "$in_ci" = 1 ]; then
    echo "setup.sh: CI=true: the glTF validator could not be installed" >&2
    exit 1
  fi
  echo "setup.sh: warning: the glTF validator could not be installed: its tests will be skipped" >&2
fi

# The loader complains without a runtime directory; give it a private one.
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "${XDG_RUNTIME_DIR}" ]; then
  export XDG_RUNTIME_DIR="$PWD/$BUILD_DIR/xdg-runtime"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi

if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$BUILD_DIR" -j"$(nproc)"

if [ "$mode" = render ]; then
  # Default scene and output: scenes/cornell_box.gltf -> out/cornell_box.exr + .png
  "./$BUILD_DIR/luz" render
else
  status=0
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" || status=$?
  # Every shipped scene passes the Khronos glTF validator with no errors (also a ctest entry).
  validator=0
  tools/validate_gltf.sh || validator=$?
  if [ "$validator" = 77 ] && [ "$in_ci" != 1 ]; then
    echo "setup.sh: warning: the glTF validator could not be installed (npm registry unreachable?): scenes not validated" >&2
  elif [ "$validator" != 0 ]; then
    status=$validator
  fi
  if [ "${LUZ_SKIP_SANITIZERS:-0}" != 1 ]; then
    SAN_DIR="$BUILD_DIR-sanitize"
    if [ ! -f "$SAN_DIR/build.ninja" ]; then
      cmake -S . -B "$SAN_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLUZ_SANITIZE=ON
    fi
    cmake --build "$SAN_DIR" -j"$(nproc)"
    # The path-traced accuracy anchors (label "accuracy") ran above; their code runs here
    # through the reference tests, at a fraction of the time. So do the slowest end-to-end tests
    # (15-37 s each here, a third of this pass) whose code a cheaper test below runs too: the
    # curved mirror (CurvedGlass: shading normals in the extended form factors), the distant
    # emitter (DirectPixel.CpuAndGpuAgree), the image too big for the device (the release pass;
    # its host side is one allocation probe), the window's reflection and element screenshots
    # (InterleavedReflectionPass..., ElementsShowFromTheFirstFrame...), the open plane at rho 0.5 (both variants)
    # (the same path at 0 and 0.999), determinism and the emission scale (every render).
    san_skip='CurvedMirror\.ExtendedRowsReflect|DirectPixel\.DistantEmitterGivesThePatchImage'
    san_skip+='|Cli\.AnImageTheDeviceCannotHold|ViewWindow\.ReflectionPassMatchesRender'
    san_skip+='|ViewWindow\.ElementsScreenshotMatchesRender|OpenScene\.ALonePlaneUnderTheSkyReadsRhoL/\(0\.5,'
    san_skip+='|Cli\.OutputIsDeterministic|EndToEnd\.EmissionScaledByAMillion'
    echo "setup.sh: the suite again under AddressSanitizer + UndefinedBehaviorSanitizer (less the accuracy anchors and nine slow end-to-end tests that ran above)"
    ctest --test-dir "$SAN_DIR" --output-on-failure -j"$(nproc)" -LE accuracy -E "$san_skip" || status=$?
  fi
  exit $status
fi
