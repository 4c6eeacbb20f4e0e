#!/usr/bin/env bash
# Sets graspvs up on a Debian 12 machine: installs the Debian packages it needs (as root; quiet
# and quick when all are there), makes OpenBLAS the BLAS that LibTorch loads, links the bundled
# Cornell sample to datasets/cornell-sample, and builds Release into build/.
#
#   scripts/setup.sh            everything above
#   GRASPVS_ROS=1               also Debian's ROS 1 packages, and a build that requires them: the
#                               ROS node build/graspvs_ros and its test (docs/ros.md); GRASPVS_ROS=0
#                               leaves the node out; unset: built if the packages are there
#   GRASPVS_CORNELL_SAMPLE=DIR  use another copy of the sample (default: ../shared/data/cornell)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake ninja-build g++ pkg-config
  libtorch-dev libopenblas0-openmp   # without OpenBLAS, LibTorch's matmul is 10-25x slower
  libdnnl-dev                        # oneDNN headers for the fast inference paths (serve/onednn.h),
                                     # the same libdnnl.so.2 (2.6.3) that libtorch-dev loads
  libopencv-dev libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  zlib1g-dev                         # CRC-32 of checkpoint weights
  libisal-dev                        # ISA-L igzip: PNG decoding 2.7x faster than OpenCV's (serve's requests)
  libcpp-httplib-dev                 # graspvs serve (HTTP)
  libgloo-dev                        # data-parallel training: c10d's Gloo headers (train/data_parallel.cc)
  libgtest-dev libboost-dev          # tests: GoogleTest, Boost.Geometry as a polygon reference
  python3-torch                      # benchmarks and reference tests against PyTorch
  python3-opencv                     # the Python twin (python/graspvs): images and the window rule
  libonnx-dev                        # graspvs export --format onnx (the libonnx LibTorch links)
  clang-14 libclang-rt-14-dev        # scripts/fuzz.sh: libFuzzer with ASan and UBSan
  opencv-doc                         # its examples/data photos are VS scene textures
)
# The ROS 1 node (apps/graspvs_ros) and its test (tests/ros): only when asked for.
case ${GRASPVS_ROS:-} in
  1|ON|on)
    ros_cmake=ON
    packages+=(
      libroscpp-dev libcv-bridge-dev libsensor-msgs-dev libgeometry-msgs-dev libstd-msgs-dev  # the node
      python3-roslaunch rosout           # roscore and roslaunch (the launch file)
      python3-rospy python3-rostopic python3-sensor-msgs python3-geometry-msgs python3-std-msgs  # its test
    ) ;;
  0|OFF|off) ros_cmake=OFF ;;
  "") ros_cmake=AUTO ;;
  *) echo "setup: GRASPVS_ROS must be 1 or 0, not '$GRASPVS_ROS'" >&2; exit 1 ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) != 0 ]]; then
    echo "setup: these Debian packages are missing; run as root to install them: ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# LibTorch resolves libblas.so.3 through Debian's alternatives: make sure it is OpenBLAS.
alt=libblas.so.3-x86_64-linux-gnu
want=/usr/lib/x86_64-linux-gnu/openblas-openmp/libblas.so.3
if [[ $(readlink -f /etc/alternatives/$alt 2>/dev/null) != "$(readlink -f $want)" ]]; then
  if [[ $(id -u) == 0 ]]; then
    update-alternatives --quiet --set $alt $want
  else
    echo "setup: warning: libblas.so.3 is not OpenBLAS (run as root to fix it)" >&2
  fi
fi

# The real 85-image Cornell sample: linked, never copied into the repository.
sample=${GRASPVS_CORNELL_SAMPLE:-../shared/data/cornell}
if [[ ! -f $sample/pcd0100r.png ]]; then
  echo "setup: the Cornell sample is not at $sample (set GRASPVS_CORNELL_SAMPLE=DIR)" >&2
  exit 1
fi
if [[ ! -e datasets/cornell-sample || $(readlink -f datasets/cornell-sample) != "$(readlink -f "$sample")" ]]; then
  ln -sfn "$(readlink -f "$sample")" datasets/cornell-sample
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DGRASPVS_ROS=$ros_cmake >/dev/null
if ! cmake --build build --parallel "$(nproc)" >build/build.log 2>&1; then
  grep -E -A5 'error|FAILED' build/build.log | head -60 >&2
  echo "setup: build failed; full log in build/build.log" >&2
  exit 1
fi
