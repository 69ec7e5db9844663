#!/usr/bin/env bash
# Installs every Debian 12 (bookworm) package edgegrasp needs. The one place that lists them.
# Idempotent: it installs only what is missing, so `make` can call it whenever a tool is absent.
set -euo pipefail

PACKAGES=(
  # build
  build-essential cmake ninja-build pkg-config git ccache clang clang-format libclang-rt-14-dev xxd
  curl
  # cross builds for the edge boards, tested under qemu-user
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user
  # test and benchmark frameworks (googletest = sources, built per target)
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  # libraries
  libeigen3-dev libboost-dev libboost-system-dev libssl-dev openssl libspdlog-dev libfmt-dev
  libcli11-dev libopencv-dev libtorch-dev libxnnpack-dev libpthreadpool-dev nlohmann-json3-dev
  # image codecs the learned codec is compared against
  libturbojpeg0-dev libjpeg62-turbo-dev libwebp-dev libopenjp2-7-dev libavif-dev libavif-bin
  # training and export (Debian's PyTorch, for /usr/bin/python3)
  python3 python3-pytest python3-numpy python3-scipy python3-torch python3-torchvision python3-onnx
  python3-matplotlib python3-skimage python3-sklearn python3-pil python3-opencv opencv-doc
  libopenblas0-openmp libtcmalloc-minimal4
  # photo textures of the rendered grasp scenes' leave-out set (training/render/sources.py)
  mypaint-data-extras
  # codec v2: wider training photos (ukui) and its unseen evaluation photos (lomiri; training/codec/photos.py)
  ukui-wallpapers lomiri-wallpapers-16.04 lomiri-wallpapers-20.04
  # hardware-in-loop VM (vcan) and metrics checks
  qemu-system-x86 qemu-system-arm busybox-static can-utils prometheus xz-utils cpio
  # scale-out: the balancer of the failover test (deploy/haproxy)
  haproxy
  # the Wireshark dissector's test (tools/wireshark)
  tshark
  # the ROS 1 node (ros/): Debian 12's ROS 1 (roscpp, messages, gencpp/genpy, roscore)
  ros-core libroscpp-dev libsensor-msgs-dev libcv-bridge-dev libvisualization-msgs-dev
  libstd-msgs-dev libgeometry-msgs-dev ros-std-msgs ros-geometry-msgs ros-message-generation
  python3-genmsg python3-gencpp python3-genpy python3-std-msgs python3-geometry-msgs catkin
  # the gripper's DBC decoded by an independent CAN tool in a test (Debian 12 has no cantools)
  python3-canmatrix
  # packages and deployment checks (scripts/package.sh): .deb checks, unit verification
  lintian dpkg-dev systemd
)
# Node.js and npm validate the Kubernetes manifests (deploy/validate). Debian's where no node is
# installed at all; a machine that has its own Node.js keeps it (Debian's npm would conflict).
if ! command -v node > /dev/null 2>&1 || ! command -v npm > /dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

# `make models` (scripts/bootstrap.sh --models) also renders scenes with Blender (~300 MB).
if [ "${1:-}" = "--models" ]; then
  PACKAGES+=(blender)
fi

# The edge boards' own libraries for the cross builds (Debian multiarch): OpenSSL for the robot's
# TLS link and the model-id SHA-256 check, Boost for Asio's CMake package. They co-install with
# the amd64 ones (cross.md); the toolchain files keep the other architecture's libc out of qemu.
CROSS_ARCHS=(arm64 armhf)
for a in "${CROSS_ARCHS[@]}"; do
  PACKAGES+=("libssl-dev:$a" "libboost-dev:$a")
done

# The npm validators, pinned by deploy/validate/package-lock.json (the npm registry only).
npm_validators() {
  local dir
  dir=$(cd "$(dirname "$0")/../deploy/validate" && pwd)
  [ -d "$dir/node_modules" ] && return 0
  echo "bootstrap: npm ci in deploy/validate"
  npm ci --prefix "$dir" --no-audit --no-fund --loglevel=error ||
    echo "bootstrap: WARNING: npm ci in deploy/validate failed; the manifest checks will fail" >&2
}

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "bootstrap: all ${#PACKAGES[@]} packages present"
  npm_validators
  exit 0
fi
echo "bootstrap: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
for a in "${CROSS_ARCHS[@]}"; do
  dpkg --print-foreign-architectures | grep -qx "$a" || $SUDO dpkg --add-architecture "$a"
done
$SUDO apt-get -o DPkg::Lock::Timeout=600 update -qq
$SUDO apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "${missing[@]}"
npm_validators
echo "bootstrap: done"
