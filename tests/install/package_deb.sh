#!/usr/bin/env bash
# The Debian package: `cpack -G DEB` makes sphsim_<version>_<arch>.deb holding the program and its
# data, with its libraries' packages in Depends; unpacked anywhere, it finds its data.
#   package_deb.sh BUILD_DIR VERSION NATIVE(ON/OFF)
set -euo pipefail
build=$(cd "$1" && pwd -P)
version=$2
native=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/sphsim-deb-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
arch=$(dpkg --print-architecture)

if [ "$native" = ON ]; then
  # A -march=native build is refused unless asked for, with the way out in the message.
  if cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/refused" > "$tmp/refused.log" 2>&1; then
    fail "cpack packaged a -march=native build without being asked"
  fi
  grep -q "SPHSIM_NATIVE=OFF" "$tmp/refused.log" || { cat "$tmp/refused.log"; fail "the refusal does not say what to do"; }
fi
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg" -D CPACK_SPHSIM_PACKAGE_NATIVE=ON > "$tmp/cpack.log" 2>&1 \
  || { cat "$tmp/cpack.log"; fail "cpack -G DEB"; }
deb=$tmp/pkg/sphsim_${version}_${arch}.deb
[ -f "$deb" ] || { ls "$tmp/pkg"; fail "no $deb"; }

files=$(dpkg-deb -c "$deb" | awk '{print $NF}')
for f in ./usr/bin/sphsim ./usr/share/sphsim/shaders/particle.vert ./usr/share/sphsim/scripts/dam_break.lua \
         ./usr/share/sphsim/scripts/validation/resting_tank.lua ./usr/share/sphsim/assets/meshes/hull.obj \
         ./usr/share/sphsim/assets/reference/marin_kleefsman2005_spheric_test2_full.csv; do
  grep -qx "$f" <<<"$files" || fail "the package lacks $f"
done
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
names=$(tr ',' '\n' <<<"$depends" | awk '{print $1}')
for p in libc6 libstdc++6 libgomp1 liblua5.4-0 libosmesa6 libglfw3 libfmt9 libgl1; do
  grep -qxF "$p" <<<"$names" || fail "Depends lacks $p"
done
[ "$(dpkg-deb -f "$deb" Package)" = sphsim ] || fail "Package is not sphsim"
dpkg-deb -f "$deb" Recommends | grep -qw ffmpeg || fail "Recommends lacks ffmpeg"

dpkg-deb -x "$deb" "$tmp/root"
"$tmp/root/usr/bin/sphsim" --data-paths | grep -qx "data: $tmp/root/usr/share/sphsim (installed)" \
  || fail "the unpacked program does not find its data"
echo "package: ok ($(basename "$deb"))"
