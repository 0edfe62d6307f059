#!/bin/sh
# install_juggles.sh BUILD_DIR SOURCE_DIR: cmake --install into a temporary prefix, then a short lockstep run of
# the installed juggler-run with SOURCE_DIR hidden. Exit 0 when it juggles, 77 (skipped) without root or
# mount namespaces, 1 otherwise.
set -eu
build=$1
src=$2
tmp=$(mktemp -d /tmp/juggler-install.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
if [ "$(id -u)" != 0 ] || ! unshare --mount true 2> /dev/null; then
  echo "skipped: needs root and mount namespaces (unshare --mount) to hide the source tree"
  exit 77
fi
unset JUGGLER_CONFIG_DIR
# In the namespace: the source tree (and a build tree inside it) replaced by an empty tmpfs.
unshare --mount sh -c "
  mount -t tmpfs juggler-hidden '$src' || exit 3
  [ -z \"\$(ls -A '$src')\" ] || exit 4
  cd '$tmp' && '$tmp/prefix/bin/juggler-run' one_ball_max --lockstep --seconds 10 --min-catches 5 --no-plot --out '$tmp/run'
" > "$tmp/run.log" 2>&1 || {
  rc=$?
  cat "$tmp/run.log"
  echo "the installed juggler-run failed (exit $rc) with $src hidden"
  exit 1
}
grep -q '"ok": true' "$tmp/run/summary.json" || { cat "$tmp/run.log"; echo "summary not ok"; exit 1; }
grep -E '^(run:|simulated|== )' "$tmp/run.log"
echo "installed: $(ls "$tmp/prefix/bin" | wc -l) binaries, $(find "$tmp/prefix/share/juggler/configs" -name '*.yaml' | wc -l) configuration files"
