# Wheels and an sdist for PyPI. One abi3 wheel per platform (pyo3 abi3-py310: CPython 3.10
# and every later one), built by maturin; each wheel is installed on its own runner and
# smoke-tested (import, simd_level(), a short demo) before anything is published.
#
# On a tag vX.Y.Z (the version in Cargo.toml) the wheels and the sdist go to PyPI by trusted
# publishing: on PyPI, add a trusted publisher for this repository, this workflow file
# (release.yml) and the environment "pypi"; no token is stored. Run by hand
# (workflow_dispatch), it builds and tests everything and publishes nothing.
name: release

on:
  push:
    tags:
      - "v*"
  workflow_dispatch:

permissions:
  contents: read

jobs:
  wheels:
    name: wheel ${{ matrix.name }}
    runs-on: ${{ matrix.runner }}
    strategy:
      fail-fast: false
      matrix:
        include:
          # manylinux: auto is manylinux2014 (glibc 2.17) for both Linux targets.
          - { name: linux-x86_64, runner: ubuntu-24.04, target: x86_64, manylinux: auto }
          - { name: linux-aarch64, runner: ubuntu-24.04-arm, target: aarch64, manylinux: auto }
          - { name: macos-x86_64, runner: macos-15-intel, target: x86_64 }
          - { name: macos-arm64, runner: macos-15, target: aarch64 }
          - { name: windows-x86_64, runner: windows-2025, target: x64 }
    steps:
      - uses: actions/checkout@3d3c42e5aac5ba805825da76410c181273ba90b1  # v7.0.1
        with:
          persist-credentials: false
      - uses: actions/setup-python@5fda3b95a4ea91299a34e894583c3862153e4b97  # v7.0.0
        with:
          python-version: "3.10"  # the abi3 floor: the smoke test runs on the oldest supported
      - name: Build the wheel
        uses: PyO3/maturin-action@e83996d129638aa358a18fbd1dfb82f0b0fb5d3b  # v1.51.0
        with:
          target: ${{ matrix.target }}
          manylinux: ${{ matrix.manylinux }}
          rust-toolchain: stable  # Cargo.toml's rust-version is 1.89 (the AVX-512 intrinsics)
          args: --release --locked --out dist
      - name: Smoke test (install, simd_level, a short demo)
        shell: bash
        run: |
          set -euxo pipefail
          ls -l dist
          python -m venv smoke
          if [ -d smoke/Scripts ]; then bin="$PWD/smoke/Scripts"; exe=.exe; else bin="$PWD/smoke/bin"; exe=; fi
          "$bin/python$exe" -m pip install --upgrade pip
          "$bin/python$exe" -m pip install dist/*.whl
          cd "$RUNNER_TEMP"  # away from the source tree: the installed package is imported
          "$bin/python$exe" -c "import photomoments as pm; print(pm.__version__, pm.simd_level(), pm.__file__)"
          "$bin/photomoments$exe" demo --out demo --iterations 20
          test -s demo/summary.json
      - name: Smoke test at the lower SIMD levels (x86_64 Linux)
        if: matrix.name == 'linux-x86_64'
        shell: bash
        run: |
          set -euxo pipefail
          bin="$PWD/smoke/bin"
          cd "$RUNNER_TEMP"
          best="$("$bin/python" -c 'import photomoments; print(photomoments.simd_level())')"
          for level in avx2 scalar; do
            if [ "$level" = avx2 ] && [ "$best" = scalar ]; then continue; fi
            PHOTOMOMENTS_SIMD=$level "$bin/python" -c 'import photomoments; print(photomoments.simd_level())'
            PHOTOMOMENTS_SIMD=$level "$bin/photomoments" demo --out "demo-$level" --iterations 20
            test -s "demo-$level/summary.json"
          done
      - uses: actions/upload-artifact@bbbca2ddaa5d8feaa63e36b76fdaad77386f024f  # v7.0.0
        with:
          name: wheel-${{ matrix.name }}
          path: dist/*.whl
          if-no-files-found: error

  sdist:
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@3d3c42e5aac5ba805825da76410c181273ba90b1  # v7.0.1
        with:
          persist-credentials: false
      - name: Build the sdist
        uses: PyO3/maturin-action@e83996d129638aa358a18fbd1dfb82f0b0fb5d3b  # v1.51.0
        with:
          command: sdist
          args: --out dist
      - uses: actions/setup-python@5fda3b95a4ea91299a34e894583c3862153e4b97  # v7.0.0
        with:
          python-version: "3.12"
      - name: The sdist builds and imports (Rust is on this runner)
        shell: bash
        run: |
          set -euxo pipefail
          python -m venv sdist-check
          sdist-check/bin/python -m pip install dist/*.tar.gz
          py="$PWD/sdist-check/bin/python"
          cd "$RUNNER_TEMP" && "$py" -c "import photomoments; print(photomoments.simd_level())"
      - uses: actions/upload-artifact@bbbca2ddaa5d8feaa63e36b76fdaad77386f024f  # v7.0.0
        with:
          name: sdist
          path: dist/*.tar.gz
          if-no-files-found: error

  publish:
    name: publish to PyPI
    if: github.event_name == 'push' && startsWith(github.ref, 'refs/tags/v')
    needs: [wheels, sdist]
    runs-on: ubuntu-24.04
    environment:
      name: pypi
      url: https://pypi.org/p/photomoments
    permissions:
      id-token: write  # trusted publishing
    steps:
      - uses: actions/checkout@3d3c42e5aac5ba805825da76410c181273ba90b1  # v7.0.1
        with:
          persist-credentials: false
      - name: The tag is the version in Cargo.toml
        shell: bash
        env:
          TAG: ${{ github.ref_name }}
        run: |
          version="$(sed -n 's/^version = "\(.*\)"$/\1/p' Cargo.toml | head -n 1)"
          echo "tag $TAG, Cargo.toml $version"
          test "$TAG" = "v$version"
      - uses: actions/download-artifact@3e5f45b2cfb9172054b4087a40e8e0b5a5461e7c  # v8.0.1
        with:
          path: dist
          merge-multiple: true
      - run: ls -l dist
      # The maintainers' release branch, not a hash: the newest release whose hash could be
      # checked when this was written (v1.8.14, 2024) bundles a twine that rejects the
      # Metadata-Version 2.4 that maturin 1.16 writes. Pin a current release by hash.
      - uses: pypa/gh-action-pypi-publish@release/v1  # zizmor: ignore[unpinned-uses]
