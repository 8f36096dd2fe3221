"""The bindings against truths from outside them: `paper_table --json` (the Rust binary),
the rigid-body identities the terms must satisfy, and a Python PD-plus-gravity controller
against the built-in `pd_gravity`."""

import json
import os
import pathlib
import signal
import subprocess
import threading
import time
import _thread

import numpy as np
import pytest

import smc_arm

ROOT = pathlib.Path(__file__).resolve().parents[2]


def paper_table_json():
    """The paper study as the Rust `paper_table` example prints it (built by `cargo test`)."""
    binary = os.environ.get("SMC_ARM_PAPER_TABLE")
    command = [binary] if binary else ["cargo", "run", "--quiet", "--example", "paper_table", "--"]
    out = subprocess.run(command + ["--json"], cwd=ROOT, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_table_i_equals_paper_table_to_the_last_digit():
    runs = smc_arm.Scenario.paper().run()
    reference = paper_table_json()["controllers"]
    assert [r.controller for r in runs] == ["proposed", "sfssmc"]
    for run, ref in zip(runs, reference):
        assert run.status == "complete"
        for key in ["rmse_deg", "max_abs_e_after_deg", "rms_tau", "max_abs_tau", "torque_tv_per_s"]:
            assert run.metrics[key] == ref["metrics"][key], key
    # The recorded series: samples x joints, e = q - q_ref.
    run = runs[0]
    assert run.q.shape == (len(run.t), 3)
    np.testing.assert_array_equal(run.e, run.q - run.q_ref)


def test_model_terms_satisfy_the_rigid_body_identities():
    model = smc_arm.Model.crs_a465()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, dq, ddq = rng.uniform(-1, 1, (3, model.dof))
        h = model.mass_matrix(q)
        np.testing.assert_allclose(h, h.T, rtol=0, atol=1e-14)
        assert np.all(np.linalg.eigvalsh(h) > 0)
        bias = model.bias(q, dq)
        np.testing.assert_allclose(model.rnea(q, dq, ddq), h @ ddq + bias, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(model.rnea(q, np.zeros(3), np.zeros(3)), model.gravity(q), atol=1e-14)
        c = model.coriolis(q, dq)
        np.testing.assert_allclose(c @ dq + model.gravity(q), bias, rtol=1e-10, atol=1e-12)
        # dH/dt - 2C is skew-symmetric (dH/dt by central differences along dq).
        eps = 1e-6
        hdot = (model.mass_matrix(q + eps * dq) - model.mass_matrix(q - eps * dq)) / (2 * eps)
        n = hdot - 2 * c
        np.testing.assert_allclose(n, -n.T, atol=1e-7)
        tau = rng.uniform(-5, 5, model.dof)
        ddq_f = model.forward_dynamics(q, dq, tau)
        np.testing.assert_allclose(
            h @ ddq_f + bias + model.damping * dq, tau, rtol=1e-10, atol=1e-10
        )


class PdGravity:
    """tau = -Kp e - Kd de + g(q), written as the built-in law writes it."""

    name = "python_pd"

    def __init__(self, model, kp, kd):
        self.model, self.kp, self.kd = model, kp, kd

    def compute(self, t, q, dq, q_ref, dq_ref, ddq_ref):
        return -self.kp * (q - q_ref) - self.kd * (dq - dq_ref) + self.model.gravity(q)


def test_a_python_pd_controller_equals_the_builtin_one():
    scenario = smc_arm.Scenario.paper()
    scenario.duration = 2.0
    builtin, python = scenario.run(
        controllers=[
            {"law": "pd_gravity", "kp": 400.0, "kd": 40.0, "lambda": 10.0},
            PdGravity(scenario.model, 400.0, 40.0),
        ]
    )
    assert python.controller == "python_pd"
    assert builtin.status == python.status == "complete"
    np.testing.assert_allclose(
        python.metrics["rmse_deg"], builtin.metrics["rmse_deg"], rtol=0, atol=1e-9
    )


class Broken:
    name = "broken"

    def __init__(self, result=None, exception=None):
        self.result, self.exception = result, exception

    def compute(self, t, q, dq, q_ref, dq_ref, ddq_ref):
        if self.exception is not None and t > 0.01:
            raise self.exception
        return self.result if self.result is not None else np.zeros(3)


def test_a_failing_python_controller_raises_smc_arm_error_with_its_cause():
    scenario = smc_arm.Scenario.paper()
    scenario.duration = 0.1
    with pytest.raises(smc_arm.Error) as info:
        scenario.run(controllers=[Broken(exception=KeyError("gain"))])
    assert "broken" in str(info.value) and "t = 0.01" in str(info.value)
    assert isinstance(info.value.__cause__, KeyError)
    with pytest.raises(smc_arm.Error, match="2 torques: expected 3"):
        scenario.run(controllers=[Broken(result=[0.0, 0.0])])
    with pytest.raises(smc_arm.Error, match=r"tau\[1\] = NaN"):
        scenario.run(controllers=[Broken(result=[0.0, float("nan"), 0.0])])


def test_bad_input_is_a_clear_error():
    with pytest.raises(smc_arm.Error, match="nonexistent.toml"):
        smc_arm.Scenario.load("/nonexistent.toml")
    assert issubclass(smc_arm.Error, ValueError)
    model = smc_arm.Model.crs_a465()
    with pytest.raises(smc_arm.Error, match="q has 2 entries: expected 3"):
        model.mass_matrix([0.0, 0.0])
    scenario = smc_arm.Scenario.paper()
    with pytest.raises(smc_arm.Error, match="kq"):
        scenario.run(controllers=[{"law": "pd_gravity", "kq": 1.0}])
    with pytest.raises(smc_arm.Error, match="nope"):
        scenario.run(controllers=["nope"])
    with pytest.raises(smc_arm.Error, match="plant"):
        scenario.run(plant="mujoco")


def test_ctrl_c_stops_a_long_run_promptly():
    scenario = smc_arm.Scenario.paper()
    scenario.duration = 200.0
    # A process started in the background by a non-interactive shell (a CI job) inherits SIGINT
    # ignored, and Python then leaves it so: Ctrl-C's own handler is installed for the test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, _thread.interrupt_main)
    try:
        timer.start()
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            scenario.run()
        assert time.monotonic() - started < 5.0
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)


def test_a_sweep_returns_the_rows_as_an_arrow_table(tmp_path):
    pa = pytest.importorskip("pyarrow")
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        f'name = "py"\nscenario = "{ROOT}/assets/scenarios/paper.toml"\n'
        '[[grid]]\nkey = "simulation.duration"\nvalues = [0.1]\n'
        '[[grid]]\nkey = "simulation.control_rate"\nvalues = [5000.0, 20000.0]\n'
    )
    table = smc_arm.sweep(sweep, out=tmp_path / "out", threads=2)
    assert isinstance(table, pa.Table)
    assert table.num_rows == 4
    assert set(table.column("controller").to_pylist()) == {"proposed", "sfssmc"}
    csv = (tmp_path / "out" / "results.csv").read_text().splitlines()
    assert csv[0].split(",") == table.column_names
    assert len(csv) == 5


def rust_example(name, *args):
    """A Rust example's stdout: the binary `cargo test` built, else `cargo run`."""
    built = ROOT / "target" / "debug" / "examples" / name
    command = [str(built)] if built.is_file() else ["cargo", "run", "--quiet", "--example", name, "--"]
    out = subprocess.run(command + list(args), cwd=ROOT, check=True, capture_output=True, text=True)
    return out.stdout


def test_a_locked_urdf_model_equals_the_rust_library_to_the_bit():
    urdf = ROOT / "assets" / "crs_a465" / "crs_a465.urdf"
    model = smc_arm.Model.from_urdf(urdf, lock={"elbow": 0.4})
    assert model.dof == 2 and model.joint_names == ["waist", "shoulder"]
    q, dq = [0.3, -0.7], [1.1, 0.25]
    rust = json.loads(rust_example(
        "model_terms", "--urdf", str(urdf), "--lock", "elbow=0.4", "--q=0.3,-0.7", "--dq=1.1,0.25"
    ))
    assert model.mass_matrix(q).tolist() == rust["H"]
    assert model.coriolis(q, dq).tolist() == rust["C"]
    assert model.gravity(q).tolist() == rust["g"]
    assert model.damping.tolist() == rust["D"]


def test_the_starter_scenario_of_a_urdf_runs_every_law():
    urdf = ROOT / "assets" / "crs_a465" / "crs_a465.urdf"
    scenario = smc_arm.Scenario.starter(urdf, duration=0.3)
    assert set(scenario.controllers) == set(smc_arm.laws())
    runs = scenario.run(controllers=["pid", "super_twisting"])
    assert [r.status for r in runs] == ["complete", "complete"]
    assert runs[0].tau.shape == (len(runs[0].t), 3)


def test_a_kinematic_urdf_loads_with_inertia_from_geometry(tmp_path):
    """The CRS A465 with its <inertial> elements removed: refused as massless, naming the
    remedy; with a density its links are solids of their shapes, their mass linear in it."""
    text = (ROOT / "assets/crs_a465/crs_a465.urdf").read_text()
    while "<inertial>" in text:
        start = text.index("<inertial>")
        text = text[:start] + text[text.index("</inertial>", start) + len("</inertial>"):]
    urdf = tmp_path / "kinematic.urdf"
    urdf.write_text(text)
    with pytest.raises(smc_arm.Error, match="inertia-from-geometry"):
        smc_arm.Model.from_urdf(urdf)
    q = np.array([0.3, -0.2, 0.5])
    light = smc_arm.Model.from_urdf(urdf, density=1000.0)
    heavy = smc_arm.Model.from_urdf(urdf, density=2000.0)
    assert np.allclose(heavy.mass_matrix(q), 2.0 * light.mass_matrix(q), rtol=1e-12)
    with pytest.raises(ValueError, match="not both"):
        smc_arm.Model.from_urdf(urdf, density=1000.0, mass=3.0)


MIMIC_GRIPPER = """<robot name="mimic_gripper">
  <link name="base"/>
  {upper}{palm}{finger1}{finger2}{knuckle}
  <joint name="arm" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <joint name="wrist" type="revolute"><parent link="upper"/><child link="palm"/>
    <origin xyz="0 0.05 0.4" rpy="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="30" velocity="2"/></joint>
  <joint name="f1" type="prismatic"><parent link="palm"/><child link="finger1"/>
    <origin xyz="0 0.02 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <joint name="f2" type="prismatic"><parent link="palm"/><child link="finger2"/>
    <origin xyz="0 -0.02 0.05"/><axis xyz="0 1 0"/><limit lower="-0.04" upper="0.01" effort="20" velocity="0.2"/>
    <mimic joint="f1" multiplier="-1" offset="0.01"/></joint>
  <joint name="knuckle" type="revolute"><parent link="palm"/><child link="knuckle_link"/>
    <origin xyz="0.03 0 0.05" rpy="0 0.3 0"/><axis xyz="0.6 0 0.8"/><limit lower="-1" upper="1.5" effort="5" velocity="2"/>
    <mimic joint="f1" multiplier="20" offset="0.1"/></joint>
</robot>"""


def _link(name, mass):
    return (
        f'<link name="{name}"><inertial><origin xyz="0.01 0.005 0.02"/><mass value="{mass}"/>'
        f'<inertia ixx="{0.01 * mass}" iyy="{0.012 * mass}" izz="{0.008 * mass}" '
        f'ixy="{1e-4 * mass}" ixz="{-2e-4 * mass}" iyz="{5e-5 * mass}"/></inertial></link>'
    )


def test_mimic_joints_equal_pinocchio_mimic_model(tmp_path):
    """A gripper whose second finger and knuckle follow the first finger (<mimic>): its terms
    over the independent joints equal Pinocchio's mimic model (buildModelFromUrdf(...,
    mimic=True)) at random states."""
    pin = pytest.importorskip("pinocchio")
    urdf = tmp_path / "mimic_gripper.urdf"
    urdf.write_text(MIMIC_GRIPPER.format(
        upper=_link("upper", 3.0), palm=_link("palm", 0.6), finger1=_link("finger1", 0.1),
        finger2=_link("finger2", 0.12), knuckle=_link("knuckle_link", 0.05),
    ))
    model = smc_arm.Model.from_urdf(urdf)
    assert model.joint_names == ["arm", "wrist", "f1"]
    assert model.mimic_joints == [("f2", "f1", -1.0, 0.01), ("knuckle", "f1", 20.0, 0.1)]
    ref = pin.buildModelFromUrdf(str(urdf), mimic=True)
    ref.gravity.linear = np.array([0.0, 0.0, -9.81])
    assert ref.nv == 3
    data = ref.createData()
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = rng.uniform([-2, -2, 0], [2, 2, 0.04])
        dq = rng.uniform(-1, 1, 3)
        h = pin.crba(ref, data, q)
        h = np.triu(h) + np.triu(h, 1).T
        assert np.allclose(model.mass_matrix(q), h, rtol=0, atol=1e-12 * np.abs(h).max())
        bias = pin.rnea(ref, data, q, dq, np.zeros(3))
        assert np.allclose(model.bias(q, dq), bias, rtol=0, atol=1e-12 * np.abs(bias).max())


def test_the_bands_hold_the_control_samples_between_recorded_ones(tmp_path):
    """The paper's study records at 1 kHz of a 20 kHz control: each recorded sample's band is
    the least, largest and mean value over the 20 control samples it stands for, as a run that
    records every control sample shows them."""
    text = (ROOT / "assets/scenarios/paper.toml").read_text()
    urdf = (ROOT / "assets/crs_a465/crs_a465.urdf").as_posix()
    text = text.replace('"../crs_a465/crs_a465.urdf"', f'"{urdf}"')
    assert "record_rate = 1000.0" in text
    full = tmp_path / "full.toml"
    full.write_text(text.replace("record_rate = 1000.0", "record_rate = 20000.0"))
    decimated_scenario = smc_arm.Scenario.paper()
    full_scenario = smc_arm.Scenario.load(full)
    for scenario in (decimated_scenario, full_scenario):
        scenario.duration = 0.2
    decimated = decimated_scenario.run(controllers=["sfssmc"])[0]
    every = full_scenario.run(controllers=["sfssmc"])[0]
    assert every.t.shape[0] == 20 * decimated.t.shape[0]
    np.testing.assert_array_equal(every.t[::20], decimated.t)
    for name in ("tau", "s", "e"):
        band, signal = getattr(decimated, f"{name}_band"), getattr(every, name)
        # Recording every control sample, the band is the signal itself.
        full_band = getattr(every, f"{name}_band")
        for key in ("min", "max", "mean"):
            np.testing.assert_array_equal(full_band[key], signal)
        for j in range(1, decimated.t.shape[0]):
            window = signal[20 * j - 19 : 20 * j + 1]
            np.testing.assert_array_equal(band["min"][j], window.min(axis=0))
            np.testing.assert_array_equal(band["max"][j], window.max(axis=0))
            np.testing.assert_allclose(band["mean"][j], window.mean(axis=0), rtol=1e-12, atol=1e-12)
    # SFSSMC's switching term chatters between recorded samples: the torque's band is wide.
    widest = float((decimated.tau_band["max"] - decimated.tau_band["min"]).max())
    assert widest > 1.0, widest
