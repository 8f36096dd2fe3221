#!/usr/bin/env bash
# Takes a README screenshot of a viewer recording, reproducibly, on a headless Linux machine.
#
#   scripts/screenshot.sh RECORDING.rrd OUT.png [WIDTHxHEIGHT]
#
# Needs: the matching viewer and its Python SDK (pip install rerun-sdk==0.36.3; the Python beside
# the `rerun` on PATH is used, or $PYTHON), and a Vulkan driver (a software one does: Debian's
# mesa-vulkan-drivers). No display: the viewer runs headless (`rerun --headless`).
#
# The recording is sent to a headless viewer on a port of its own, and screenshots are taken
# every 3 s until two in a row are the same: the viewer has then loaded everything (meshes,
# the blueprint) and played to the end. (`rerun --screenshot-to` takes its picture after a fixed
# number of frames, which on a busy machine is before the recording has loaded.)
set -euo pipefail
rrd=${1:?usage: scripts/screenshot.sh RECORDING.rrd OUT.png [WIDTHxHEIGHT]}
out=${2:?usage: scripts/screenshot.sh RECORDING.rrd OUT.png [WIDTHxHEIGHT]}
size=${3:-1600x900}
command -v rerun >/dev/null || { echo "screenshot.sh: rerun not found (see the header of this script)" >&2; exit 1; }
python=${PYTHON:-$(dirname "$(command -v rerun)")/python3}
[[ -x "$python" ]] || python=python3
"$python" -c 'import rerun' 2>/dev/null || {
  echo "screenshot.sh: $python cannot import rerun (pip install rerun-sdk==0.36.3, or set PYTHON)" >&2
  exit 1
}
[[ -s "$rrd" ]] || { echo "screenshot.sh: no recording at $rrd" >&2; exit 1; }
log=$(mktemp --suffix=.log)
# A port of its own: rerun's default 9876 may be held by a viewer already open.
port=$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
# In a session of its own: `rerun` from pip is a wrapper that starts the viewer as its child,
# and stopping the wrapper alone would leave the viewer running; the whole group is stopped.
setsid rerun --headless --port "$port" --window-size "$size" --hide-welcome-screen >"$log" 2>&1 &
viewer=$!
trap 'kill -TERM -- "-$viewer" 2>/dev/null || true; rm -f "$log"' EXIT
set +e
timeout 600 "$python" - "$rrd" "$out" "$port" "$viewer" <<'PY'
import hashlib, os, socket, sys, time
import rerun as rr
from rerun.experimental import ViewerClient

rrd, out, port, viewer = sys.argv[1], os.path.abspath(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
deadline = time.monotonic() + 60
while True:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=1).close()
        break
    except OSError:
        if time.monotonic() > deadline or not os.path.exists(f"/proc/{viewer}"):
            sys.exit("the headless viewer did not listen (its output follows)")
        time.sleep(0.5)
url = f"rerun+http://127.0.0.1:{port}/proxy"
rr.init("smc_arm")
rr.connect_grpc(url)
rr.log_file_from_path(rrd)
rr.get_global_data_recording().flush()
client = ViewerClient.connect(url)
tmp = out + ".part.png"
previous = None
for _ in range(100):
    time.sleep(3)
    client.save_screenshot(tmp)
    written = os.path.exists(tmp) and os.path.getsize(tmp) > 0
    digest = hashlib.sha256(open(tmp, "rb").read()).hexdigest() if written else None
    if digest is not None and digest == previous:
        os.replace(tmp, out)
        sys.exit(0)
    previous = digest
sys.exit("the view did not settle within 300 s")
PY
code=$?
set -e
if [[ $code -ne 0 ]] || [[ ! -s "$out" ]]; then
  echo "screenshot.sh: no image (exit $code); the viewer's output:" >&2
  tail -n 40 "$log" >&2
  if grep -q "Failed to get render context" "$log"; then
    echo "screenshot.sh: the viewer found no Vulkan driver (it fell back to GL, which headless" \
      "mode cannot use); a software one does: apt-get install mesa-vulkan-drivers" >&2
  fi
  rm -f "$out.part.png"
  exit 1
fi
echo "wrote $out"
