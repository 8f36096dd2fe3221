"""Checks this project's model of any URDF against Pinocchio's (pip package `pin`).

At random states inside the joint ranges (|q| <= 0.5 rad or m where a joint has no range),
the mass matrix H(q), the bias C(q, dq) dq + g(q) and the gravity g(q) from Pinocchio (crba,
rnea with ddq = 0, computeGeneralizedGravity) must equal this project's (the model_terms
example's JSON) to 1e-9 relative to each term's largest entry, with the joints in the same
order. Prints the largest relative differences; exits non-zero on a mismatch, naming the
state and the term. Meshes are not needed (Pinocchio builds the model without geometry).

usage: python check_urdf_pinocchio.py URDF MODEL_TERMS_BINARY [STATES]

The joints of `model_terms` are the URDF's moving joints in Pinocchio's depth-first order, but
those with a `<mimic>` (both sides model them as following their leader: Pinocchio's
`buildModelFromUrdf(path, mimic=True)`, whose bias C dq + g comes from its RNEA);
a URDF with a floating or planar joint is refused by model_terms, and a URDF this project
loads only with --balance-inertia is not the same model as Pinocchio's.
"""

import json
import subprocess
import sys

import numpy as np
import pinocchio as pin

TOLERANCE = 1e-9


def ours(binary, urdf, q, dq):
    out = subprocess.run(
        [
            binary,
            "--urdf",
            urdf,
            "--q=" + ",".join(map(repr, q)),
            "--dq=" + ",".join(map(repr, dq)),
        ],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    terms = json.loads(out)
    names = [j["name"] for j in terms["joints"]]
    h = np.array(terms["H"])
    c = np.array(terms["C"])
    g = np.array(terms["g"])
    return names, h, c @ np.array(dq) + g, g


def main():
    urdf, binary = sys.argv[1], sys.argv[2]
    states = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    # mimic=True: a <mimic> joint follows its leader (Pinocchio's JointModelMimic, no
    # coordinate of its own), as in this project's model.
    model = pin.buildModelFromUrdf(urdf, mimic=True)
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    data = model.createData()
    coordinates = [i for i in range(1, model.njoints) if model.joints[i].shortname() != "JointModelMimic"]
    names = [model.names[i] for i in coordinates]
    joints = [model.joints[i] for i in coordinates]
    if any(j.nv != 1 for j in joints):
        sys.exit(f"{urdf}: a joint of Pinocchio's model has other than one velocity; not compared")
    # One angle or offset per joint (this project's q); Pinocchio writes a continuous joint's
    # angle as (cos, sin).
    lower = np.array([model.lowerPositionLimit[j.idx_q] if j.nq == 1 else -0.5 for j in joints])
    upper = np.array([model.upperPositionLimit[j.idx_q] if j.nq == 1 else 0.5 for j in joints])
    lower = np.where(np.isfinite(lower), lower, -0.5)
    upper = np.where(np.isfinite(upper), upper, 0.5)
    # Pinocchio gives joints without a range [0, 0] or huge ranges: keep |q| <= 0.5 there.
    empty = upper - lower <= 0
    lower = np.where(empty | (lower < -1e6), -0.5, lower)
    upper = np.where(empty | (upper > 1e6), 0.5, upper)
    rng = np.random.default_rng(7)
    worst = {"H": 0.0, "C dq + g": 0.0, "g": 0.0}
    failed = False
    for state in range(states):
        angles = rng.uniform(lower, upper)
        dq = rng.uniform(-1.0, 1.0, model.nv)
        our_names, h, bias, g = ours(binary, urdf, angles.tolist(), dq.tolist())
        q = np.zeros(model.nq)
        for j, x in zip(joints, angles):
            if j.nq == 1:
                q[j.idx_q] = x
            else:
                q[j.idx_q : j.idx_q + 2] = [np.cos(x), np.sin(x)]
        if our_names != names:
            sys.exit(f"{urdf}: joint order differs: ours {our_names}, Pinocchio's {names}")
        h_pin = pin.crba(model, data, q)
        h_pin = np.triu(h_pin) + np.triu(h_pin, 1).T
        bias_pin = pin.rnea(model, data, q, dq, np.zeros(model.nv))
        g_pin = pin.computeGeneralizedGravity(model, data, q)
        for name, a, b in [("H", h, h_pin), ("C dq + g", bias, bias_pin), ("g", g, g_pin)]:
            scale = max(np.abs(b).max(), 1e-12)
            rel = np.abs(a - b).max() / scale
            worst[name] = max(worst[name], rel)
            if rel > TOLERANCE:
                failed = True
                print(f"MISMATCH state {state} {name}: {rel:.2e} relative", file=sys.stderr)
    summary = ", ".join(f"{k} {v:.1e}" for k, v in worst.items())
    print(f"{urdf.split('/')[-1]}: {model.nv} joints, {states} states, largest relative difference: {summary}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
