#!/usr/bin/env bash
# Installs every Debian package dextrack's build and tests need. Idempotent and non-interactive:
# packages already present are not touched, so a second run does nothing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config        # toolchain
  libmujoco-dev libqhull-dev              # MuJoCo 2.2 physics plugin
  libgl-dev libopengl-dev                 # MuJoCo's CMake package asks for OpenGL
  liburdfdom-dev                          # URDF parsing (scene model)
  libboost-dev                            # Boost.DLL (plugin host)
  libyaml-cpp-dev                         # configs
  libeigen3-dev                           # math
  libtbb-dev                              # parallel worlds
  libcli11-dev nlohmann-json3-dev         # CLI, JSON outputs
  libhdf5-dev                             # reference datasets
  libceres-dev                            # retargeting (nonlinear least squares)
  libbullet-dev libode-dev                # Bullet and ODE physics plugins
  libtorch-dev libopenblas0-openmp        # the ppo_il learner (OpenMP BLAS: 10x faster than pthreads)
  catch2                                  # tests
  libopenmpi-dev openmpi-bin              # dextrack mine under mpirun (MPI ranks)
  python3 python3-numpy python3-h5py      # tools/ importers and their tests
  python3-torch                           # unpickling TACO's hand poses (torch tensors)
  chromium                                # the viewer's browser test (headless)
  libosmesa6-dev libpng-dev ffmpeg        # dextrack render: MuJoCo offscreen on OSMesa, PNG, MP4
  python3-matplotlib                      # tools/plot_run.py: plots as SVG/PNG files
  clang libclang-rt-14-dev                # fuzz/: libFuzzer harnesses with ASan/UBSan (CTest fuzz/smoke)
)
# The viewer is bundled with npm at build time. A machine may have Node.js and npm from elsewhere
# (NodeSource); take Debian's only when there is no npm at all.
command -v npm > /dev/null || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
