#!/usr/bin/env bash
# Build ViSP's current source (only core, visual_features, vs and robot) outside the repo,
# for benches/visp/visp_mapping_peer.cpp and mapping_servo.cpp (docs/visp.md, "ViSP's current
# source: DCT and PCA"). robot is there for vpImageSimulator and vpSimulatorCamera, which
# ViSP's photometricMappingVisualServoing example uses; io and gui are off (the peers read
# PGM themselves and display nothing).
#
#   benches/visp/build_visp_current.sh [SRC_GIT_DIR] [PREFIX]
#
# SRC_GIT_DIR: a clone or bare mirror of https://github.com/lagadic/visp (default: the
# `fetch` tool's mirror /work/.mirror/lagadic+visp/repo); PREFIX: the install prefix
# (default /work/visp-current). Sources go to /tmp/visp-src, the build to /tmp/visp-build.
# Needs cmake, g++, make, liblapack-dev (apt-get install -y cmake liblapack-dev): ViSP's SVD
# then calls the reference LAPACK, as Debian's ViSP 3.5 does (GSL, if installed, would be
# preferred otherwise).
#
# Pinned commit: efb30f05ad48e06db9bfd9537203edbe79fcadc3 (2026-07-01, "Merge pull request
# #1979"), the commit /work/research/methods.md was read at.
# Measured on this machine (2 cores shared with other jobs, nice -n 10, make -j2):
#   configure 32.3 s wall; build + install 568.7 s wall (223.2 s user), 2026-12-16, ViSP 3.7.1,
#   g++ 12.2.0, while other jobs kept the load average at 8-10.
set -euo pipefail
COMMIT=efb30f05ad48e06db9bfd9537203edbe79fcadc3
GIT_DIR=${1:-/work/.mirror/lagadic+visp/repo}
PREFIX=${2:-/work/visp-current}
SRC=/tmp/visp-src
BUILD=/tmp/visp-build
JOBS=${JOBS:-2}

rm -rf "$SRC" && mkdir -p "$SRC"
# The mirror lacks some large blobs under script/ and doc/: export only what the build reads
# (of doc/, the man page the install wants).
paths="$(git --git-dir="$GIT_DIR" ls-tree --name-only "$COMMIT" \
        | grep -vE '^(script|doc|tutorial|apps|demo|platforms|samples)$') doc/man"
# shellcheck disable=SC2086
git --git-dir="$GIT_DIR" archive "$COMMIT" -- $paths | tar -x -C "$SRC"

off=""
for m in ar blob detection dnn_tracker gui imgproc io java klt mbt me rbt sensor tt tt_mi vision; do
  off="$off -DBUILD_MODULE_visp_$m=OFF"
done
rm -rf "$BUILD" && mkdir -p "$BUILD"
# shellcheck disable=SC2086
/usr/bin/time -f 'configure: %e s wall, %U s user' nice -n 10 cmake -S "$SRC" -B "$BUILD" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$PREFIX" \
  -DBUILD_TESTS=OFF -DBUILD_EXAMPLES=OFF -DBUILD_DEMOS=OFF -DBUILD_TUTORIALS=OFF \
  -DBUILD_APPS=OFF -DBUILD_JAVA=OFF -DBUILD_PYTHON_BINDINGS=OFF -DUSE_PYBIND11=OFF \
  -DBUILD_DEPRECATED_FUNCTIONS=OFF \
  -DUSE_OPENCV=OFF -DUSE_EIGEN3=OFF -DUSE_OPENMP=OFF -DUSE_X11=OFF -DUSE_XML2=OFF \
  -DUSE_JPEG=OFF -DUSE_PNG=OFF -DUSE_ZLIB=OFF -DUSE_PCL=OFF -DUSE_COIN3D=OFF \
  -DUSE_PANDA3D=OFF -DUSE_NLOHMANN_JSON=OFF -DUSE_REALSENSE2=OFF -DUSE_DC1394=OFF \
  -DUSE_V4L2=OFF -DUSE_ZBAR=OFF -DUSE_DMTX=OFF -DUSE_LIBUSB_1=OFF -DUSE_LIBFREENECT=OFF \
  -DUSE_OGRE=OFF -DUSE_YARP=OFF -DUSE_GTK2=OFF \
  -DUSE_APRILTAG=OFF -DBUILD_APRILTAG=OFF -DUSE_CATCH2=OFF -DBUILD_CATCH2=OFF \
  "-DUSE_BLAS/LAPACK=Netlib" \
  -DWITH_SIMDLIB=OFF -DWITH_STBIMAGE=OFF -DWITH_TINYEXR=OFF -DWITH_MINIZ=OFF \
  -DWITH_PUGIXML=OFF -DWITH_QBDEVICE=OFF -DWITH_TAKKTILE2=OFF -DWITH_POLOLU=OFF \
  $off
/usr/bin/time -f 'build+install: %e s wall, %U s user' nice -n 10 \
  cmake --build "$BUILD" --target install -j "$JOBS"
echo "installed in $PREFIX (ViSP $COMMIT)"
