#!/usr/bin/env bash
# luz set-up on Debian 12, in one command (idempotent, quick when nothing changed):
#
#   ./setup.sh           install missing Debian packages, build (CMake + Ninja, Release) and render
#                        the default scene to out/cornell_box.exr and out/cornell_box.png
#   ./setup.sh --test    the same set-up, then the whole test suite with ctest, the Khronos glTF
#                        validator over scenes/*.gltf (tools/validate_gltf.sh), then the suite
#                        again in an AddressSanitizer + UndefinedBehaviorSanitizer build (all but
#                        the path-traced accuracy anchors and twenty-two slow tests whose code a
#                        cheaper test covers, named below; the first pass ran them all)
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
    # through the reference tests, at a fraction of the time. So do the slowest end-to-end and
    # device tests (5-37 s each under the sanitizers here) whose host code a cheaper test below
    # runs too; the release pass runs them all. Each with what covers it here:
    #   CurvedMirror.ExtendedRows...            shading normals in the extended form factors (CurvedGlass)
    #   DirectPixel.DistantEmitter...           the per-pixel direct light (DirectPixel.CpuAndGpuAgree)
    #   Cli.AnImageTheDeviceCannotHold, ViewWindow.AWindowTheDeviceCannotHold: their host side is
    #     one allocation probe, bisected (18 s under the sanitizers, 0.5 s without)
    #   ViewWindow.ReflectionPassMatchesRender  the window's ray pass (Interleaved..., ...Highlights)
    #   ViewWindow.ElementsScreenshot...        the element view (ElementsShowFromTheFirstFrame...)
    #   OpenScene lone plane at rho 0.5, and at 0.999 on the device: the same code at rho 0 / 0.999 CPU
    #   Cli.OutputIsDeterministic, EndToEnd.EmissionScaledByAMillion: every render
    #   ShotEnergyGpu shot by shot on hostile models 1-4: model 0 shot by shot, 0-4 batched
    #   ProgressiveGpu.MatchesTheDirectSolver / .FurnaceWithGpuHemicubes: ...FurnaceFromMatrixColumns,
    #     ...GpuHemicubeShotsMatchTheCpuTwin (float64 shots: FloatAndDouble/GpuNearOneFurnace)
    #   Jacobi/GpuNearOneFurnace at 0.999 in float: the same sweeps at 0.99
    #   MirrorLights.DirectPixelAndPatchImagesAgreeInMean (77 s here, 15 s in release): the mirror
    #     images' first shot and its split (the other MirrorLights tests, DirectPixel.FurnacesAreUnchanged)
    #   LightStrata.SharedSetIsLessNoisy... (25 s here, 3 s in release): 3 000 seeds of the same
    #     sampling the other LightStrata tests and Antialias.CpuAndGpuAgree... run
    #   ViewWindow.StillViewSumsSubpixelSamples... (20 s here): the window's sample sum, which
    #     ViewWindow.DirectPixelAccumulates... runs too at the presets' --spp 4
    #   CausticLight.DirectPixelKeepsTheLightRays... (four luz renders): the mirrored shot's split,
    #     which MirrorLights.RadiosityWithoutDirectKeepsTheMirroredShot checks on the same path
    san_skip='CurvedMirror\.ExtendedRowsReflect|DirectPixel\.DistantEmitterGivesThePatchImage'
    san_skip+='|Cli\.AnImageTheDeviceCannotHold|ViewWindow\.AWindowTheDeviceCannotHold|ViewWindow\.ReflectionPassMatchesRender'
    san_skip+='|ViewWindow\.ElementsScreenshotMatchesRender|OpenScene\.ALonePlaneUnderTheSkyReadsRhoL/\((0\.5,|0\.999, true)'
    san_skip+='|Cli\.OutputIsDeterministic|EndToEnd\.EmissionScaledByAMillion'
    san_skip+='|ShotEnergyGpu\.UnshotPowerNeverGrowsAndMatchesTheCpu/\([1-4], false\)'
    san_skip+='|ProgressiveGpu\.MatchesTheDirectSolverOnTheSameMatrix|ProgressiveGpu\.FurnaceWithGpuHemicubes'
    san_skip+='|Jacobi/GpuNearOneFurnace\.EverySolverIsWithinItsBoundConvergedOrNot/\(0\.999, .*, false\)'
    san_skip+='|MirrorLights\.DirectPixelAndPatchImagesAgreeInMean'
    san_skip+='|LightStrata\.SharedSetIsLessNoisyThanIndependentSetsUnderAnAreaLight|ViewWindow\.StillViewSumsSubpixelSamples'
    san_skip+='|CausticLight\.DirectPixelKeepsTheLightRaysInTheIndirectPart'
    echo "setup.sh: the suite again under AddressSanitizer + UndefinedBehaviorSanitizer (less the accuracy anchors and the slow tests named above, which ran in the release pass)"
    ctest --test-dir "$SAN_DIR" --output-on-failure -j"$(nproc)" -LE accuracy -E "$san_skip" || status=$?
  fi
  exit $status
fi
