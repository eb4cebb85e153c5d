#!/usr/bin/env bash
# The installed program, moved: installs into a temporary prefix, copies the prefix to a second
# place and removes the first, then runs the copy from an unrelated folder. Each run must succeed
# and open no file under the source or build tree (checked with strace when it can trace here,
# and always with the program's own --data-paths report). Also: a copy of the bare binary has no
# data and says so instead of reading the source tree.
#   installed_run.sh BUILD_DIR SOURCE_DIR VERSION
set -euo pipefail
build=$(cd "$1" && pwd -P)
src=$(cd "$2" && pwd -P)
version=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/sphsim-install-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/first" > "$tmp/install.log"
cp -a "$tmp/first" "$tmp/moved"
rm -rf "$tmp/first"
prefix=$tmp/moved
exe=$prefix/bin/sphsim
mkdir "$tmp/work"
cd "$tmp/work"

paths=$("$exe" --data-paths)
echo "$paths"
grep -qx "data: $prefix/share/sphsim (installed)" <<<"$paths" || fail "--data-paths does not name the moved prefix"
grep -qx "shaders: $prefix/share/sphsim/shaders" <<<"$paths" || fail "--data-paths: shaders"
"$exe" --version | grep -q "^sphsim $version" || fail "--version does not start with 'sphsim $version'"
if [ -e "$src/.git" ] && git -C "$src" rev-parse HEAD > /dev/null 2>&1; then
  "$exe" --version | grep -qE "^sphsim $version \(git [0-9a-f]{12}\)$" || fail "--version does not name the git commit"
fi

# strace records every file the program names; usable where the kernel lets it trace.
traced=()
if strace -f -qq -o /dev/null true 2>/dev/null; then
  traced=(strace -f -qq -e trace=%file -o)
else
  echo "strace cannot trace here: checking with --data-paths only"
fi
run() {  # run LOG ARGS...: the installed program, traced into LOG when strace works
  local log=$1; shift
  if [ ${#traced[@]} -gt 0 ]; then "${traced[@]}" "$log" "$exe" "$@"; else "$exe" "$@"; fi
}
untouched() {  # untouched LOG: no file under the source or build tree was named
  [ ${#traced[@]} -gt 0 ] || return 0
  if grep -F -e "\"$src/" -e "\"$build/" "$1"; then fail "$1: the installed program opened files of the source or build tree"; fi
}

run "$tmp/dam.trace" dam_break --headless --frames 3 --png-every 3 --no-progress > "$tmp/dam.log" 2>&1 \
  || { cat "$tmp/dam.log"; fail "sphsim dam_break"; }
[ -s out/frame_000003.png ] || fail "no out/frame_000003.png"
untouched "$tmp/dam.trace"

# The window's renderer reads the same shaders (ctest runs under xvfb-run in CI).
if [ -n "${DISPLAY:-}" ]; then
  run "$tmp/win.trace" dam_break --quit-after-frames 2 --screenshot shot.png --no-progress > "$tmp/win.log" 2>&1 \
    || { cat "$tmp/win.log"; fail "sphsim dam_break in a window"; }
  grep -q "in a window" "$tmp/win.log" || { cat "$tmp/win.log"; fail "no window was opened"; }
  [ -s shot.png ] || fail "no shot.png from the window"
  untouched "$tmp/win.trace"
fi

# A validation scene, by name from the installed scenes.
run "$tmp/mm.trace" validation/dam_break_martin_moyce --headless --frames 1 --no-render --no-progress > "$tmp/mm.log" 2>&1 \
  || { cat "$tmp/mm.log"; fail "sphsim validation/dam_break_martin_moyce"; }
untouched "$tmp/mm.trace"

# The report's reads (a validation scene and the measured data) with the MARIN case cut to 0.02 s:
# the whole `report --quick` takes about 11 minutes on two cores.
run "$tmp/report.trace" report --quick --marin-only --marin-set duration=0.02 --out report > "$tmp/report.log" 2>&1 \
  || { cat "$tmp/report.log"; fail "sphsim report"; }
grep -q "H1 height RMS" report/marin.md || fail "report/marin.md has no height table"
untouched "$tmp/report.trace"
if [ ${#traced[@]} -gt 0 ]; then
  # The trace sees the reads (so its silence about the source tree means something).
  grep -qF "$prefix/share/sphsim/assets/reference/marin_kleefsman2005_spheric_test2_full.csv" "$tmp/report.trace" \
    || fail "the trace does not show the reference data read from the prefix"
  grep -qF "$prefix/share/sphsim/shaders/particle.vert" "$tmp/dam.trace" || fail "the trace does not show the shaders read"
fi

# The shipped scenes by name, and a copy to edit that runs where it was copied.
"$exe" scenes | grep -q "^  dam_break  *Dam break" || fail "sphsim scenes does not list dam_break with its description"
"$exe" scenes --copy dam_break my_tank.lua > /dev/null
cmp -s my_tank.lua "$prefix/share/sphsim/scripts/dam_break.lua" || fail "my_tank.lua differs from the shipped dam_break"
"$exe" my_tank.lua --headless --frames 1 --no-render --no-progress > /dev/null 2>&1 || fail "the copied scene does not run"

# The bare binary without its data: an error that names what to do, not a read of the source tree.
mkdir "$tmp/bare"
cp "$build/sphsim" "$tmp/bare/sphsim"
if "$tmp/bare/sphsim" dam_break --headless --frames 1 > "$tmp/bare.log" 2>&1; then fail "the bare binary ran"; fi
grep -q "cannot find the program's data" "$tmp/bare.log" || { cat "$tmp/bare.log"; fail "the bare binary's message"; }
echo "installed run: ok"
