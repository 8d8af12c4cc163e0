#!/usr/bin/env bash
# Packages a robot-side build as BUILD/shoal-robot_VERSION_ARCH.deb: shoal-camera, shoal-vision,
# shoal-controller and shoal-robot, the robot model and the scenarios (/usr/share/shoal/config),
# the systemd unit template shoal-robot@.service and an example /etc/shoal/robot-ID.yaml. Its
# Depends are what dpkg-shlibdeps reads off the binaries: Debian 12 package names only (for a
# cross build, from the sysroot's dpkg database).
# Usage: scripts/make-deb.sh amd64|arm64|armel BUILD
set -euo pipefail
arch=${1:?usage: make-deb.sh amd64|arm64|armel BUILD}
build=${2:?usage: make-deb.sh amd64|arm64|armel BUILD}
src=$(cd "$(dirname "$0")/.." && pwd)
case "$arch" in
  amd64) triple=x86_64-linux-gnu ;;
  arm64) triple=aarch64-linux-gnu ;;
  armel) triple=arm-linux-gnueabi ;;
  *) echo "make-deb: unknown architecture '$arch'" >&2; exit 2 ;;
esac
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
[[ -n "$version" ]] || { echo "make-deb: $build is not a configured build" >&2; exit 1; }
programs=(shoal-camera shoal-vision shoal-controller shoal-robot)
for p in "${programs[@]}"; do
  [[ -x "$build/bin/$p" ]] || { echo "make-deb: $build/bin/$p was not built" >&2; exit 1; }
done

stage="$build/deb"
rm -rf "$stage"
mkdir -p "$stage/DEBIAN" "$stage/usr/bin" "$stage/usr/share/shoal/config" \
  "$stage/lib/systemd/system" "$stage/usr/share/doc/shoal-robot/examples" "$stage/etc/shoal"
strip=strip
[[ "$arch" == "$(dpkg --print-architecture)" ]] || strip=$triple-strip
for p in "${programs[@]}"; do
  install -m 0755 "$build/bin/$p" "$stage/usr/bin/$p"
  "$strip" --strip-unneeded "$stage/usr/bin/$p"
done
cp "$src/config/bluebot.yaml" "$stage/usr/share/shoal/config/"
cp -r "$src/config/scenarios" "$src/config/profiles" "$stage/usr/share/shoal/config/"
install -m 0644 "$src/config/robot/shoal-robot@.service" "$stage/lib/systemd/system/"
install -m 0644 "$src/config/robot/robot-1.yaml" "$stage/usr/share/doc/shoal-robot/examples/"
cat > "$stage/usr/share/doc/shoal-robot/README" <<DOC
shoal-robot $version: a Bluebot's camera, vision and controller (shoal's robot side).
Write /etc/shoal/robot-ID.yaml (examples/robot-1.yaml shows every key), then
  systemctl enable --now shoal-robot@ID
DOC

# Depends: dpkg-shlibdeps over the binaries, in a scratch tree it can read a control file from.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/debian"
printf 'Source: shoal\nMaintainer: shoal <shoal@localhost>\n\nPackage: shoal-robot\nArchitecture: any\n' \
  > "$work/debian/control"
shlib_args=()
if [[ "$arch" != "$(dpkg --print-architecture)" ]]; then
  sysroot=$(cd "$build/sysroot" && pwd)
  shlib_args=(-l"$sysroot/usr/lib/$triple" -l"$sysroot/lib/$triple")
  # dpkg-shlibdeps finds the libraries in the sysroot, then asks dpkg-query which package holds
  # each and where its shlibs and symbols files are; a sysroot made by extraction has no dpkg
  # database, so this dpkg-query answers from the index robot-sysroot.sh keeps of its packages.
  idx="$sysroot/var/lib/shoal-dpkg"
  [[ -d "$idx" ]] || { echo "make-deb: $sysroot has no package index (scripts/robot-sysroot.sh)" >&2; exit 1; }
  mkdir -p "$work/bin"
  cat > "$work/bin/dpkg-query" <<QUERY
#!/usr/bin/env bash
case "\$1" in
  --search)
    shift; [[ "\$1" == -- ]] && shift
    for f in "\$@"; do
      p=\${f#$sysroot}
      for q in "\$p" "\${p/#\/usr\/lib\//\/lib\/}" "\${p/#\/lib\//\/usr\/lib\/}"; do
        owner=\$(grep -lxF -- "\$q" $idx/*.list | head -1)
        if [[ -n "\$owner" ]]; then owner=\${owner##*/}; echo "\${owner%.list}: \$f"; break; fi
      done
    done ;;
  --control-path)
    if [[ -f "$idx/\$2.\$3" ]]; then echo "$idx/\$2.\$3"; fi ;;
  *) exec /usr/bin/dpkg-query "\$@" ;;
esac
QUERY
  chmod +x "$work/bin/dpkg-query"
  export PATH="$work/bin:$PATH"
fi
bins=()
for p in "${programs[@]}"; do bins+=("$(cd "$stage/usr/bin" && pwd)/$p"); done
depends=$(cd "$work" && DEB_HOST_ARCH=$arch dpkg-shlibdeps "${shlib_args[@]}" -O "${bins[@]}" 2>"$work/err" |
  sed -n 's/^shlibs:Depends=//p') || { cat "$work/err" >&2; exit 1; }
[[ -n "$depends" ]] || { echo "make-deb: dpkg-shlibdeps found no dependencies" >&2; cat "$work/err" >&2; exit 1; }

size=$(du -sk --exclude=DEBIAN "$stage" | cut -f1)
cat > "$stage/DEBIAN/control" <<CONTROL
Package: shoal-robot
Version: $version
Architecture: $arch
Maintainer: shoal <shoal@localhost>
Installed-Size: $size
Depends: $depends
Section: science
Priority: optional
Description: Bluebot robot side of the shoal simulator
 The programs a Bluebot runs in shoal's loop and on its own: shoal-camera (its two cameras
 onto its camera bus), shoal-vision (the leader's LEDs to a leader estimate), shoal-controller
 (the estimate and depth to fin commands) and shoal-robot, which the systemd unit
 shoal-robot@ID.service uses to run them with the settings of /etc/shoal/robot-ID.yaml.
CONTROL
out="$build/shoal-robot_${version}_${arch}.deb"
dpkg-deb --root-owner-group --build "$stage" "$out" > /dev/null
echo "make-deb: $out ($(du -k "$out" | cut -f1) KiB; Depends: $depends)"
