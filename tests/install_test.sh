#!/bin/sh
# The library as a user meets it:
#  1. make install into a scratch prefix;
#  2. the whole C program of README.md's "Using the library", taken from
#     README.md itself, built and run with the README's own command lines (each
#     indented "$ " line, run with sh; the indented lines after one are its
#     output, compared byte for byte).  The section's first block stands for a
#     system PREFIX (pkg-config and the loader search it: emulated here with
#     PKG_CONFIG_PATH and LD_LIBRARY_PATH); the next ones, one after the other
#     in one shell, for another PREFIX, run with neither set, only PREFIX;
#  3. the same program linked statically through pkg-config --static;
#  4. make uninstall, and nothing left;
#  5. a user's build with other flags, make OPT=-O3 into a separate tree (no
#     -Werror there: a new warning must not stop it), and no warning either.
set -eu
dir=${1:-build/install-test}
rm -rf "$dir"
mkdir -p "$dir/readme"
dir=$(cd "$dir" && pwd)
prefix=$dir/prefix
make --no-print-directory -s install PREFIX="$prefix" >/dev/null

# --- 2. README.md's program and command lines
awk -v d="$dir/readme" '
  /^## / { insec = ($0 == "## Using the library"); next }
  !insec { next }
  /^```c$/ { inc = 1; ncode++; next }
  inc && /^```$/ { inc = 0; next }
  inc { print > (d "/prog.c"); next }
  /^    \$ / { if (!inblk) { nb++; inblk = 1 }
               nc++; cmd = substr($0, 7)
               f = d "/block." (nb == 1 ? 1 : 2) ".sh"   # one script for the other PREFIX
               printf "{ %s\n} > %s/out.%d 2>&1\n", cmd, d, nc >> f
               printf "" > (d "/exp." nc); printf "%s\n", cmd > (d "/cmd." nc)
               print nb > (d "/blk." nc); next }
  /^    / && inblk { print substr($0, 5) >> (d "/exp." nc); next }
  { inblk = 0 }
  END { print ncode + 0, nb + 0, nc + 0 > (d "/counts") }' README.md
read ncode nblocks ncmds < "$dir/readme/counts"
if [ "$ncode" -ne 1 ] || [ "$nblocks" -lt 2 ] || [ "$ncmds" -lt 4 ]; then
  echo "install test: README.md's 'Using the library' has $ncode C blocks, $nblocks command blocks, $ncmds commands"
  exit 1
fi
# (a failing command shows in its output, compared below)
(cd "$dir/readme" && PKG_CONFIG_PATH="$prefix/lib/pkgconfig" LD_LIBRARY_PATH="$prefix/lib" PREFIX= sh block.1.sh) || :
(cd "$dir/readme" && rm -f prog && env -u PKG_CONFIG_PATH -u LD_LIBRARY_PATH PREFIX="$prefix" sh block.2.sh) || :
k=1
while [ "$k" -le "$ncmds" ]; do
  if ! cmp -s "$dir/readme/out.$k" "$dir/readme/exp.$k"; then
    echo "install test: README.md, \"Using the library\": \`$(cat "$dir/readme/cmd.$k")\` printed"
    cat "$dir/readme/out.$k"
    echo "--- but README.md says ---"
    cat "$dir/readme/exp.$k"
    exit 1
  fi
  k=$((k + 1))
done
out=$(cat "$dir/readme/out.$ncmds")
[ -n "$out" ] || { echo "install test: README.md shows no output of \`$(cat "$dir/readme/cmd.$ncmds")\`"; exit 1; }

# --- 3. static linking through pkg-config --static
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
cc -std=c11 -Wall -Wextra -Werror $(pkg-config --cflags skytrain) -o "$dir/prog-static" "$dir/readme/prog.c" \
   "$prefix/lib/libskytrain.a" $(pkg-config --libs --static skytrain | sed 's/-lskytrain//')
[ "$(env -u LD_LIBRARY_PATH "$dir/prog-static")" = "$out" ]
"$prefix/bin/skytrain" --version >/dev/null
[ -f "$prefix/share/man/man1/skytrain.1" ]
[ -d "$prefix/share/skytrain/spectra" ]
# the installed library names the installed spectra (sky_spectrum_datadir),
# also when the tree was built for another PREFIX before `make install`
printf '#include <stdio.h>\n#include <skytrain.h>\nint main(void) { puts(sky_spectrum_datadir()); return 0; }\n' \
  > "$dir/datadir.c"
cc -std=c11 $(pkg-config --cflags skytrain) -o "$dir/datadir" "$dir/datadir.c" $(pkg-config --libs skytrain) \
   -Wl,-rpath,"$prefix/lib"
got=$("$dir/datadir")
[ "$got" = "$prefix/share/skytrain/spectra" ] || { echo "install test: sky_spectrum_datadir() is '$got'"; exit 1; }
# the installed program finds its spectra from any directory, also when the
# tree is moved (beside the program: BIN/../share/skytrain/spectra), and a
# name it lacks lists every place it looked (issue 12)
scratch=$(cd "$dir" && pwd)/scratch
mkdir -p "$scratch"
want=$(cd spectra/.. && build/bin/skytrain spectrum show ore-low-crosslevel --points 5)
got=$(cd "$scratch" && env -u SKYTRAIN_SPECTRA "$prefix/bin/skytrain" spectrum show ore-low-crosslevel --points 5)
[ "$got" = "$want" ] || { echo "install test: installed spectrum show from $scratch printed '$got'"; exit 1; }
moved=$(cd "$dir" && pwd)/moved
cp -R "$prefix" "$moved"
got=$(cd "$scratch" && env -u SKYTRAIN_SPECTRA "$moved/bin/skytrain" spectrum show ore-low-crosslevel --points 5)
[ "$got" = "$want" ] || { echo "install test: moved tree's spectrum show printed '$got'"; exit 1; }
msg=$(cd "$scratch" && env -u SKYTRAIN_SPECTRA "$moved/bin/skytrain" spectrum show no-such 2>&1 >/dev/null || true)
case "$msg" in
  *"in: ./spectra, "*"$moved/share/skytrain/spectra"*) ;;
  *) echo "install test: the not-found message does not list the moved tree: $msg"; exit 1 ;;
esac
rm -rf "$moved" "$scratch"
# the shipped models are installed and found by name from anywhere
[ -f "$prefix/share/skytrain/models/meisinger-cabin.model" ]
(cd "$dir" && "$prefix/bin/skytrain" params --model meisinger-cabin) | grep -q "^J_B  *30000 = inertia + mass\*lc^2$"

# --- 4. uninstall
make --no-print-directory -s uninstall PREFIX="$prefix" >/dev/null
left=$(find "$prefix" -type f | wc -l)
if [ "$left" -ne 0 ]; then echo "install test: uninstall left $left files"; find "$prefix" -type f; exit 1; fi

# --- 5. a user's build with other flags: make OPT=-O3 (WERROR= undoes the
# -Werror that make test hands down through MAKEFLAGS)
if ! make --no-print-directory -s B="$dir/o3" OPT=-O3 WERROR= build >"$dir/o3.log" 2>&1; then
  echo "install test: make OPT=-O3 failed:"; cat "$dir/o3.log"; exit 1
fi
# the compiler's warnings (FILE.c:LINE:COL: warning: ...), not make's own
if grep -Eq '\.[ch]:[0-9]+:[0-9]+: warning:' "$dir/o3.log"; then
  echo "install test: make OPT=-O3 warns:"; grep -EA3 '\.[ch]:[0-9]+:[0-9]+: warning:' "$dir/o3.log"; exit 1
fi
[ "$("$dir/o3/bin/skytrain" --version)" = "$(build/bin/skytrain --version)" ]
echo "install test: OK ($out)"
