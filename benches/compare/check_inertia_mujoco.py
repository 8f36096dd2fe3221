"""Checks this project's inertia from geometry against MuJoCo's `inertiafromgeom`.

A kinematic URDF (links with geometry and no <inertial>, as ROS-Industrial's support packages
ship them) is loaded by this project with `--inertia-from-geometry 1000` and by MuJoCo with
`<compiler inertiafromgeom="auto"/>` at its default density, 1000 kg/m^3 (the `package://`
URIs rewritten to the packages' folders, which MuJoCo does not resolve). MuJoCo fills a mesh
with its default `legacy` mesh inertia, which equals the exact solid for the convex collision
meshes such packages ship. Compared: every moving body's mass (to 1 %, the issue's target, and
reported to the digit), and H(q), C(q, dq) dq + g(q) at random states (to 1e-6 relative: MuJoCo
keeps mesh vertices in single precision). Exits non-zero on a mismatch.

usage: python check_inertia_mujoco.py URDF MODEL_TERMS_BINARY NAME=DIR [NAME=DIR ...]

NAME=DIR: where package NAME is, for MuJoCo (this project finds it above the URDF).
"""

import json
import os
import subprocess
import sys
import tempfile

import mujoco
import numpy as np

import check_models

MASS_TOLERANCE = 0.01
TERMS_TOLERANCE = 1e-6


def ours(binary, urdf, q, dq):
    out = subprocess.run(
        [binary, "--urdf", urdf, "--inertia-from-geometry", "1000",
         "--q=" + ",".join(map(repr, q)), "--dq=" + ",".join(map(repr, dq))],
        check=True, capture_output=True, text=True,
    ).stdout
    terms = json.loads(out)
    return terms, np.array(terms["H"]), np.array(terms["C"]) @ np.array(dq) + np.array(terms["g"])


def mujoco_model(urdf, packages):
    text = open(urdf).read()
    for name, folder in packages:
        text = text.replace(f"package://{name}/", os.path.abspath(folder) + "/")
    text = text.replace(
        "</robot>",
        '<mujoco><compiler inertiafromgeom="auto" discardvisual="true" fusestatic="false"'
        ' balanceinertia="false"/></mujoco></robot>',
    )
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
        f.write(text)
    try:
        # The same settings as the CRS A465's check: gravity, no contacts, limits or solver.
        return check_models.mujoco_model(f.name)
    finally:
        os.unlink(f.name)


def main():
    urdf, binary = sys.argv[1], sys.argv[2]
    packages = [a.split("=", 1) for a in sys.argv[3:]]
    model, data = mujoco_model(urdf, packages)
    terms, _, _ = ours(binary, urdf, [0.0] * model.nv, [0.0] * model.nv)
    ok = True
    for joint in terms["joints"]:
        j = model.joint(joint["name"])
        # The body the joint moves, and MuJoCo's bodies fixed below it (fusestatic off).
        body = int(j.bodyid[0])
        below = [b for b in range(model.nbody)
                 if b == body or (model.body_parentid[b] == body and model.body_jntnum[b] == 0)]
        theirs = float(sum(model.body_mass[b] for b in below))
        mine = joint["mass"]
        rel = abs(mine - theirs) / max(theirs, 1e-12)
        print(f"{joint['name']}: this project {mine:.4f} kg, MuJoCo {theirs:.4f} kg ({rel:.1e})")
        ok &= rel <= MASS_TOLERANCE
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, model.nv).tolist()
        dq = rng.uniform(-1.0, 1.0, model.nv).tolist()
        _, h, bias = ours(binary, urdf, q, dq)
        data.qpos[:] = q
        data.qvel[:] = dq
        mujoco.mj_forward(model, data)
        th = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, th)
        for what, theirs, mine in [("H", th, h), ("C dq + g", data.qfrc_bias, bias)]:
            diff = float(np.max(np.abs(theirs - mine))) / max(1.0, float(np.max(np.abs(mine))))
            worst = max(worst, diff)
            if not diff <= TERMS_TOLERANCE:
                print(f"{what} differs at q = {q}: relative {diff:.2e}")
                ok = False
    print(f"inertia from geometry: H and C dq + g equal MuJoCo's to {worst:.1e} (relative) at 5 states")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
