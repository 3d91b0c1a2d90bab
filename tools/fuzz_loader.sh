#!/usr/bin/env bash
# Fuzzes the scene loader with libFuzzer (clang 14 from Debian), AddressSanitizer and UBSan.
#
#   tools/fuzz_loader.sh [SECONDS] [JOBS]     default 1800 s, 1 job
#
# Installs clang-14 and libclang-rt-14-dev if missing, builds build-fuzz/, seeds the corpus with
# the shipped scenes, and writes findings (crash-*, leak-*, timeout-*) to build-fuzz/findings/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-1800}
jobs=${2:-1}
if ! command -v clang++-14 >/dev/null || [ ! -d /usr/lib/clang/14/lib/linux ]; then
  sudo=(); [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends clang-14 libclang-rt-14-dev
fi
if [ ! -f build-fuzz/build.ninja ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLUZ_FUZZ=ON \
    -DLUZ_BUILD_TESTS=OFF
fi
cmake --build build-fuzz --target scene_loader_fuzz
mkdir -p build-fuzz/corpus build-fuzz/findings
cp -n scenes/*.gltf build-fuzz/corpus/ 2>/dev/null || true
export LUZ_FUZZ_DIR=${LUZ_FUZZ_DIR:-/dev/shm}
parallel=()
# libFuzzer writes each job's log to fuzz-N.log in the working directory: keep them in build-fuzz.
[ "$jobs" -gt 1 ] && parallel=(-jobs="$jobs" -workers="$jobs") && cd build-fuzz && prefix=. || prefix=build-fuzz
exec "$prefix/scene_loader_fuzz" "$prefix/corpus" -artifact_prefix="$prefix/findings/" \
  -max_total_time="$seconds" "${parallel[@]}" -max_len=65536 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
