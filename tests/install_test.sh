#!/bin/sh
# make install into a scratch prefix, build a small program against the installed
# library through pkg-config, run it, then make uninstall and check nothing is left.
set -eu
dir=${1:-build/install-test}
rm -rf "$dir"
mkdir -p "$dir"
prefix=$(cd "$dir" && pwd)/prefix
make --no-print-directory -s install PREFIX="$prefix" >/dev/null
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
cat > "$dir/probe.c" <<'C'
#include <skytrain.h>
#include <stdio.h>
int main(void)
{
    sky_params p = sky_params_default();
    sky_derived d;
    if (sky_derive(&p, &d, NULL) != SKY_OK) return 1;
    printf("%s %.4f\n", sky_version(), d.omega0);
    return 0;
}
C
cc -std=c11 -Wall -Werror $(pkg-config --cflags skytrain) -o "$dir/probe" "$dir/probe.c" \
   $(pkg-config --libs skytrain) -Wl,-rpath,"$prefix/lib"
out=$("$dir/probe")
case "$out" in
  *" 1.8083") ;;
  *) echo "install test: probe printed '$out'"; exit 1 ;;
esac
# static linking through pkg-config --static as well
cc -std=c11 $(pkg-config --cflags skytrain) -o "$dir/probe-static" "$dir/probe.c" \
   "$prefix/lib/libskytrain.a" $(pkg-config --libs --static skytrain | sed 's/-lskytrain//')
[ "$("$dir/probe-static")" = "$out" ]
"$prefix/bin/skytrain" --version >/dev/null
[ -f "$prefix/share/man/man1/skytrain.1" ]
[ -d "$prefix/share/skytrain/spectra" ]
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
make --no-print-directory -s uninstall PREFIX="$prefix" >/dev/null
left=$(find "$prefix" -type f | wc -l)
if [ "$left" -ne 0 ]; then echo "install test: uninstall left $left files"; find "$prefix" -type f; exit 1; fi
echo "install test: OK ($out)"
