#!/usr/bin/env bash
# package_test.sh BUILD_DIR HAVE_STUDIO VERSION
# Builds the .deb with cpack into a temporary folder, extracts it with dpkg-deb into a temporary
# root, runs the packaged CLI there and checks the desktop integration files (validated with
# desktop-file-validate and appstreamcli when they are installed).
set -euo pipefail
build=$1 studio=$2 version=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/microdome-package-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cpack --config "$build/CPackConfig.cmake" -B "$tmp/out" >"$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log"; fail "cpack"; }
debs=("$tmp"/out/microdome_"$version"_*.deb)
[ -f "${debs[0]}" ] || { cat "$tmp/cpack.log"; ls -la "$tmp/out"; fail "no microdome_${version}_*.deb"; }
deb=${debs[0]}
echo "package: $(basename "$deb") ($(du -k "$deb" | cut -f1) KiB)"

dpkg-deb --info "$deb" >"$tmp/info"
for f in Package Version Architecture Maintainer Description Depends; do
  grep -q "^ $f:" "$tmp/info" || { cat "$tmp/info"; fail "control field $f missing"; }
done
grep -q "^ Package: microdome$" "$tmp/info" || fail "package name"
depends=$(sed -n 's/^ Depends: //p' "$tmp/info")
echo "depends: $depends"
for d in libc6 libstdc++6 libqt6core6; do
  [[ "$depends" == *"$d"* ]] || fail "Depends lacks $d"
done

root=$tmp/root
dpkg-deb -x "$deb" "$root"
need=(usr/bin/microdome usr/share/microdome/rigs/simulated.json usr/share/microdome/dome/default-374.json
      usr/share/man/man1/microdome.1 usr/share/icons/hicolor/scalable/apps/microdome.svg)
if [ "$studio" = 1 ]; then
  need+=(usr/bin/microdome-studio usr/share/applications/microdome-studio.desktop
         usr/share/metainfo/io.github.microdome.microdome.metainfo.xml
         usr/share/icons/hicolor/48x48/apps/microdome.png usr/share/icons/hicolor/256x256/apps/microdome.png)
fi
for f in "${need[@]}"; do [ -s "$root/$f" ] || fail "$f missing from the package"; done
[ -x "$root/usr/bin/microdome" ] || fail "microdome not executable"

# The packaged CLI runs from the extracted root.
cli=$root/usr/bin/microdome
"$cli" --help >"$tmp/help" || fail "microdome --help"
grep -q "usage: microdome" "$tmp/help" || fail "microdome --help output"
"$cli" --version | grep -q "$version" || fail "microdome --version"
"$cli" rig layout --out "$tmp/layout.json" --count 50 >/dev/null || fail "microdome rig layout"
[ -s "$tmp/layout.json" ] || fail "rig layout wrote nothing"
# It finds the packaged rig files (root/usr/share/microdome/rigs, next to its bin/).
"$cli" simulate --preset coin --size 32 --seed 1 --out "$tmp/coin" >/dev/null || fail "microdome simulate"
"$cli" session info "$tmp/coin" >"$tmp/info.txt" || fail "microdome session info"
grep -q "^hdr images" "$tmp/info.txt" || { cat "$tmp/info.txt"; fail "session info output"; }

# The man page is a man page of the CLI's commands.
grep -q '^\.TH MICRODOME' "$root/usr/share/man/man1/microdome.1" || fail "man page header"
grep -q 'session info' "$root/usr/share/man/man1/microdome.1" || fail "man page lacks the commands"
if command -v man >/dev/null 2>&1; then
  MANWIDTH=100 man -l "$root/usr/share/man/man1/microdome.1" 2>/dev/null | grep -q "simulate" || fail "man -l"
fi
grep -q '<svg' "$root/usr/share/icons/hicolor/scalable/apps/microdome.svg" || fail "icon is not an SVG"

if [ "$studio" = 1 ]; then
  if command -v desktop-file-validate >/dev/null 2>&1; then
    desktop-file-validate "$root/usr/share/applications/microdome-studio.desktop" || fail "desktop-file-validate"
  else
    echo "desktop-file-validate not installed: the desktop entry is not validated"
  fi
  if command -v appstreamcli >/dev/null 2>&1; then
    appstreamcli validate --no-net "$root/usr/share/metainfo/io.github.microdome.microdome.metainfo.xml" \
      || fail "appstreamcli validate"
  else
    echo "appstreamcli not installed: the metainfo is not validated"
  fi
  grep -q 'docs/images/capture-panel.png' "$root/usr/share/metainfo/io.github.microdome.microdome.metainfo.xml" \
    || fail "metainfo screenshot"
fi
echo "ok: $(basename "$deb") builds, extracts and runs"
