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
# the shipped models are installed and found by name from anywhere
[ -f "$prefix/share/skytrain/models/meisinger-cabin.model" ]
(cd "$dir" && "$prefix/bin/skytrain" params --model meisinger-cabin) | grep -q "^J_B  *30000 = inertia + mass\*lc^2$"
make --no-print-directory -s uninstall PREFIX="$prefix" >/dev/null
left=$(find "$prefix" -type f | wc -l)
if [ "$left" -ne 0 ]; then echo "install test: uninstall left $left files"; find "$prefix" -type f; exit 1; fi
echo "install test: OK ($out)"
