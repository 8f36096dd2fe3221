#!/usr/bin/env bash
# Takes a README screenshot of a viewer recording, reproducibly, on a headless Linux machine.
#
#   scripts/screenshot.sh RECORDING.rrd OUT.png [WIDTHxHEIGHT]
#
# Needs: the matching viewer (pip install rerun-sdk==0.36.3), Xvfb and a software Vulkan driver
# (Debian: apt-get install xvfb xauth mesa-vulkan-drivers), and Python with Pillow to scale the
# image down. rerun renders at twice the window size and exits with code 102 after writing the
# PNG (both expected); the image is scaled back to the window size.
set -euo pipefail
rrd=${1:?usage: scripts/screenshot.sh RECORDING.rrd OUT.png [WIDTHxHEIGHT]}
out=${2:?usage: scripts/screenshot.sh RECORDING.rrd OUT.png [WIDTHxHEIGHT]}
size=${3:-1600x900}
for tool in rerun xvfb-run python3; do
  command -v "$tool" >/dev/null || { echo "screenshot.sh: $tool not found (see the header of this script)" >&2; exit 1; }
done
tmp=$(mktemp --suffix=.png)
log=$(mktemp --suffix=.log)
trap 'rm -f "$tmp" "$log"' EXIT
# A port of its own: rerun's default 9876 may be held by a viewer already open, and rerun then
# hands the recording to that one and takes no screenshot.
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
set +e
timeout 300 xvfb-run -a -s "-screen 0 3840x2160x24" \
  rerun "$rrd" --port "$port" --window-size "$size" --screenshot-to "$tmp" >"$log" 2>&1
code=$?
set -e
if [[ $code -ne 0 && $code -ne 102 ]] || [[ ! -s "$tmp" ]]; then
  echo "screenshot.sh: rerun exited with $code and wrote no image; its output:" >&2
  tail -n 40 "$log" >&2
  exit 1
fi
python3 - "$tmp" "$out" "$size" <<'PY'
import sys
from PIL import Image
src, dst, size = sys.argv[1], sys.argv[2], sys.argv[3]
w, h = (int(v) for v in size.split("x"))
Image.open(src).convert("RGB").resize((w, h), Image.LANCZOS).save(dst, optimize=True)
PY
echo "wrote $out"
