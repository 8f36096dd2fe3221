#!/usr/bin/env python3
"""Fetch the benchmark's public robots: example-robot-data 6.0.0 from PyPI, checked.

    python3 scripts/fetch_robots.py [DIR]        (DIR defaults to robots/)

Downloads the pinned wheel with pip (no install, no dependencies), checks its SHA-256, and
unpacks the robots the benchmark uses (URDFs and meshes) into
DIR/example-robot-data/robots/<description>/. Each URDF's SHA-256 is then what
assets/benchmark/benchmark.toml records; the benchmark checks it again before it runs.
Standard library and pip only. Files are written to a temporary folder and moved into place
whole; an existing, complete DIR is left as it is.
"""

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile

PACKAGE = "example-robot-data"
VERSION = "6.0.0"
WHEEL = "example_robot_data-6.0.0-0-py3-none-any.whl"
WHEEL_SHA256 = "424092a8093411ac2cd4ccc0572382bfc6b5eb4833aa984ef5e671dd67cd0a6e"
PREFIX = "cmeel.prefix/share/example-robot-data/robots/"
# The descriptions the benchmark uses, and the SHA-256 of each URDF it loads.
ROBOTS = {
    "so_arm_description": {
        "urdf/so101.urdf": "80dc2c1029838e94687580eab3c1308ce11a0af67fa383362d44564071bf8c34",
    },
    "z1_description": {
        "urdf/z1.urdf": "0bfc0429ed53210f3867be3d8b4402c3e13b69934392223782535c99d31a76b0",
    },
    "ur_description": {
        "urdf/ur5_robot.urdf": "cede880fc2a987ef9dd23bbcda3e0ad1e7b1df8b58d638d100cfbff8ebc806cb",
    },
    "panda_description": {
        "urdf/panda.urdf": "63792d2679f22c4e41cda2c4d9d903644e628970ad0656b9eec8485113941555",
    },
}


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def complete(root):
    for description, urdfs in ROBOTS.items():
        for relative, expected in urdfs.items():
            path = os.path.join(root, description, relative)
            if not os.path.isfile(path) or sha256(path) != expected:
                return False
    return True


def main():
    target = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "robots")
    root = os.path.join(target, PACKAGE, "robots")
    if complete(root):
        print(f"{root}: every robot is there and checks; nothing to do")
        return 0
    os.makedirs(target, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target) as scratch:
        print(f"downloading {PACKAGE}=={VERSION} (about 130 MB) with pip")
        subprocess.run(
            [sys.executable, "-m", "pip", "download", f"{PACKAGE}=={VERSION}",
             "--no-deps", "--only-binary=:all:", "-d", scratch],
            check=True,
        )
        wheel = os.path.join(scratch, WHEEL)
        if not os.path.isfile(wheel):
            print(f"error: pip did not leave {WHEEL} in {scratch}", file=sys.stderr)
            return 1
        found = sha256(wheel)
        if found != WHEEL_SHA256:
            print(f"error: {WHEEL} has SHA-256 {found}, expected {WHEEL_SHA256}", file=sys.stderr)
            return 1
        staged = os.path.join(scratch, "robots")
        with zipfile.ZipFile(wheel) as z:
            for name in z.namelist():
                if not name.startswith(PREFIX) or name.endswith("/"):
                    continue
                rest = name[len(PREFIX):]
                if rest.split("/", 1)[0] not in ROBOTS:
                    continue
                out = os.path.join(staged, rest)
                os.makedirs(os.path.dirname(out), exist_ok=True)
                with z.open(name) as src, open(out, "wb") as dst:
                    shutil.copyfileobj(src, dst)
        if not complete(staged):
            print("error: the wheel's URDFs do not have the recorded SHA-256", file=sys.stderr)
            return 1
        os.makedirs(root, exist_ok=True)
        for description in ROBOTS:
            final = os.path.join(root, description)
            if os.path.exists(final):
                shutil.rmtree(final)
            os.replace(os.path.join(staged, description), final)
    for description, urdfs in ROBOTS.items():
        for relative, expected in urdfs.items():
            print(f"{expected}  {os.path.join(root, description, relative)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
