#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine: install what is missing, build, then
#   tools/bootstrap.sh run    start the main job on levels/default.json
#   tools/bootstrap.sh test   run every test with ctest
#   tools/bootstrap.sh build  only install and build
# Works as root, or as a normal user with sudo. Safe to run again: installs only what is missing
# and rebuilds incrementally (through ccache).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
mode="${1:-build}"
case "$mode" in run | test | build) ;; *)
    echo "usage: $0 run|test|build" >&2
    exit 2
    ;;
esac

packages=(
    cmake ninja-build pkg-config g++ ccache
    libeigen3-dev libembree-dev libtbb-dev nlohmann-json3-dev libcli11-dev
    libgtest-dev libbenchmark-dev gnuplot-nox
    libimgui-dev libglfw3-dev libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
    glslang-tools libglm-dev libstb-dev xvfb xauth x11-apps imagemagick xdotool
)
# tools/bootstrap.sh test also runs the suite under the sanitizers, with the fuzz targets'
# smoke runs: clang (libFuzzer lives in its runtime library). MRT_ASAN=0 leaves that pass out;
# MRT_ASAN=all also runs the two measurements it leaves to the plain pass (see below).
sanitize=0
if [ "$mode" = test ] && [ "${MRT_ASAN:-1}" != 0 ]; then
    sanitize=1
    packages+=(clang-14 libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if ((${#missing[@]})); then
    sudo=()
    if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi
    echo "Installing: ${missing[*]}"
    "${sudo[@]}" apt-get update
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 \
        install -y --no-install-recommends "${missing[@]}"
fi

jobs="$(nproc)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$jobs"

case "$mode" in
run) exec build/bin/mrt-editor levels/default.json ;;
test)
    status=0
    ctest --test-dir build --output-on-failure -j "$jobs" || status=$?
    # The suite again under AddressSanitizer + UndefinedBehaviorSanitizer, with the libFuzzer
    # targets' smoke runs (fuzz.*): clang, build-asan/, no editor (the Vulkan driver is not
    # instrumented). -O2 with Eigen's own asserts off: at -O1 Eigen's unexpanded templates made
    # the suite several times slower, and ASan checks every access anyway (README "Stability").
    # The pass starts from the module caches the plain pass wrote (build/test_cache): each
    # setting's precompute took about 30 s under the sanitizers, once per cache folder, and
    # the tests that check the precompute itself still run it there, from empty folders of
    # their own. It also checks that files a GCC build wrote load in a clang build.
    if [ "$sanitize" = 1 ]; then
        seed=""
        if [ -d build/test_cache ]; then seed="$PWD/build/test_cache"; fi
        cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug \
            "-DCMAKE_CXX_FLAGS_DEBUG=-O2 -g1 -DEIGEN_NO_DEBUG" \
            -DMRT_BUILD_EDITOR=OFF -DCMAKE_CXX_COMPILER=clang++-14 -DMRT_FUZZ=ON \
            "-DMRT_TEST_CACHE_SEED=$seed"
        cmake --build build-asan -j "$jobs"
        # The bench smoke and the probe accuracy study on the sample levels take about 4 and 5
        # minutes under the sanitizers here (the other 231 tests: 15 minutes on one core), and every
        # path they run is also run there by other tests: to stay within CI's time they run in
        # the plain pass only, unless MRT_ASAN=all; bench.plots, which reads the bench smoke's
        # output, goes with it.
        skip=()
        if [ "${MRT_ASAN:-1}" != all ]; then
            skip=(-E '^(bench\.quick|bench\.plots|ProbeAccuracy\.SampleLevels)$')
        fi
        UBSAN_OPTIONS="suppressions=$PWD/cmake/ubsan.supp:print_stacktrace=1" \
            ctest --test-dir build-asan --output-on-failure -j "$jobs" "${skip[@]}" || status=$?
    fi
    exit "$status"
    ;;
build) ;;
esac
