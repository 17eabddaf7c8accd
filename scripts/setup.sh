#!/usr/bin/env bash
# Sets a fresh Debian machine up for auvhunt: installs the Debian packages in
# scripts/packages.txt (idempotent), Node.js with npm when missing and the
# viewer's npm packages (clients/viewer), checks that libblas.so.3 is
# OpenBLAS, and configures and builds the Release tree in build/.
#   scripts/setup.sh            install (when anything is missing) and build
#   scripts/setup.sh --no-build install only
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build_dir="${AUVHUNT_BUILD_DIR:-$root/build}"

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: run as root or install sudo" >&2; exit 1; }
  sudo_cmd=(sudo)
fi

mapfile -t packages < <(grep -v '^\s*#' "$here/packages.txt" | sed '/^\s*$/d')
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} Debian packages are installed"
fi

# Node.js and npm build the 3D viewer's page script (clients/viewer): Debian's
# packages unless a Node.js with npm is already installed.
if ! command -v npm >/dev/null || ! command -v node >/dev/null; then
  echo "setup: installing Debian's nodejs and npm"
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends nodejs npm
fi
# The viewer's npm packages (three.js, esbuild; puppeteer-core and pngjs for
# the browser test), exactly as clients/viewer/package-lock.json pins them.
viewer="$root/clients/viewer"
if [ ! -f "$viewer/node_modules/.package-lock.json" ] ||
   [ "$viewer/package-lock.json" -nt "$viewer/node_modules/.package-lock.json" ]; then
  echo "setup: npm ci in clients/viewer"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
else
  echo "setup: clients/viewer's npm packages are installed"
fi

# Debian's libtorch is ~19x slower on the reference BLAS: insist on OpenBLAS.
blas="$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || true)"
case "$blas" in
  *openblas*) echo "setup: libblas.so.3 -> $blas" ;;
  *)
    echo "setup: libblas.so.3 resolves to '$blas', switching to OpenBLAS"
    "${sudo_cmd[@]}" update-alternatives --set libblas.so.3-x86_64-linux-gnu \
      /usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3
    blas="$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3)"
    case "$blas" in *openblas*) ;; *) echo "setup: OpenBLAS is not active ($blas)" >&2; exit 1 ;; esac
    ;;
esac

[ "${1:-}" = "--no-build" ] && exit 0
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j"$(nproc)"
echo "setup: built $build_dir/bin/auvhunt"
