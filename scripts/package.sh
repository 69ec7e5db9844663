#!/usr/bin/env bash
# Builds the .deb packages (CPack) for the server (amd64), the edge (amd64, arm64, armhf) and the
# models (all), then checks them and the deployment files: one PASS/FAIL line per check and a
# summary line "N passed, M failed"; exit 1 when any check failed. deploy/PACKAGING.md.
#   scripts/package.sh              configure the release trees that are missing, build the
#                                   packaged targets (no-op when up to date), cpack, then check
#   PKG_NO_BUILD=1 ...             package the trees as they are (no build step)
#   PKG_ARCHS="amd64 arm64" ...     a subset of the edge architectures (amd64 always: server, models)
# Trees: build/pkg-amd64 (release preset), build/pkg-arm64 (aarch64), build/pkg-armhf (armhf),
# all with EDGEGRASP_DEVELOPER_MODE=OFF (no tests, benchmarks or tools: only what ships).
# Packages land in build/packages/; logs of every check in build/packages/logs/.
set -uo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
cd "$src"
archs=${PKG_ARCHS:-"amd64 arm64 armhf"}
case " $archs " in *" amd64 "*) ;; *) archs="amd64 $archs" ;; esac
out=$src/build/packages
rm -rf "$out"; mkdir -p "$out/logs"
export DEPLOY_LOG=$out/logs
export CCACHE_BASEDIR=$src CCACHE_NOHASHDIR=1
source "$src/tests/deploy/lib.sh"
t_start=$SECONDS

preset_of() { case $1 in amd64) echo release ;; arm64) echo aarch64 ;; armhf) echo armhf ;; esac; }
triple_of() { case $1 in amd64) echo x86_64-linux-gnu ;; arm64) echo aarch64-linux-gnu ;; armhf) echo arm-linux-gnueabihf ;; esac; }
targets_of() {
  echo edgegrasp-edge edgegrasp-gripper-sim edgegrasp-gripper-ctl
  [ "$1" = amd64 ] && echo edgegrasp-server
}
# The packaging rules live in cmake/EdgegraspPackaging.cmake; until the root CMakeLists.txt
# includes it, CMAKE_PROJECT_INCLUDE brings it in (it defers itself to the end of the top dir).
pkg_include=()
grep -q 'include(EdgegraspPackaging)' CMakeLists.txt ||
  pkg_include=(-DCMAKE_PROJECT_INCLUDE="$src/cmake/EdgegraspPackaging.cmake")

build_tree() {  # arch
  local a=$1 b=build/pkg-$1
  if [ ! -f "$b/build.ninja" ]; then
    # -Werror stays with the test stages: a package build does not fail on a warning.
    cmake --preset "$(preset_of "$a")" -B "$b" -DEDGEGRASP_DEVELOPER_MODE=OFF -DEDGEGRASP_WERROR=OFF \
          "${pkg_include[@]}" || return 1
  fi
  nice -n 5 cmake --build "$b" -j"${JOBS:-2}" --target $(targets_of "$a")
}
cpack_tree() {  # arch
  local a=$1 b=$src/build/pkg-$1
  rm -f "$b"/*.deb
  if [ "$a" = amd64 ]; then
    (cd "$b" && cpack -G DEB) || return 1
  else
    # Cross: dpkg-shlibdeps reads the target's ELF with the target's objdump and finds the
    # target's libraries in the multiarch dpkg database (libssl3:arm64, libc6:arm64, ...).
    (cd "$b" && DEB_HOST_ARCH=$a cpack -G DEB) || return 1
  fi
  cp "$b"/*.deb "$out/"
}
for a in $archs; do
  # Always: a no-op when up to date; ninja re-runs cmake when a CMakeLists or cmake/*.cmake changed.
  [ -n "${PKG_NO_BUILD:-}" ] || check "build-$a" build_tree "$a"
  check "cpack-$a" cpack_tree "$a"
done
ls -l "$out"/*.deb
t_checks=$SECONDS

run_suite() {  # script args...: its PASS/FAIL lines count here
  local line
  while IFS= read -r line; do
    echo "$line"
    case $line in
      PASS\ *) DEPLOY_PASSED=$((DEPLOY_PASSED + 1)) ;;
      FAIL\ *) DEPLOY_FAILED=$((DEPLOY_FAILED + 1)) ;;
    esac
  done < <(bash "$@" | grep -v -E '^[0-9]+ passed, [0-9]+ failed$')
}
run_suite tests/deploy/packages.sh "$out"
run_suite tests/deploy/systemd.sh
run_suite tests/deploy/kubernetes.sh
run_suite tests/deploy/container.sh
echo "package.sh: ${SECONDS}s in all, $((SECONDS - t_checks))s of checks after the packages"
summary
