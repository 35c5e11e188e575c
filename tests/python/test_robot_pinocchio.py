"""Independent oracle for `faultpid robot`: the URDF rigid-body dynamics against Pinocchio.

For each robot a config TOML is written into tmp_path, ≥ 100 seeded random states are drawn, and
`faultpid robot --config F.toml --q=… --qdot=… --u=… --json` is run once per state. Its M, nle, g
and qddot are compared with Pinocchio on the model that the spec defines as the reference:
`pin.buildModelFromUrdf(urdf)` (mimic tags ignored, Pinocchio's default) followed by
`pin.buildReducedModel(model, joints_to_lock, q_lock)`, where joints_to_lock are the movable joints
outside base→tip plus the config's `locked` ones, held at their `locked` value or 0:

    M     = pin.crba            (upper triangle, symmetrised)
    nle   = pin.nonLinearEffects         = C(q, q̇) q̇ + g(q)
    g     = pin.computeGeneralizedGravity
    qddot = pin.aba(q, q̇, u − damping∘q̇) (viscous URDF <dynamics damping>, Coulomb friction ignored)

Error measure: ‖faultpid − pin‖∞ / max(1, ‖pin‖∞) per state and quantity, ≤ 1e-10 for all states.
`pytest -s` prints the worst error of each quantity and the time spent in the faultpid processes.

Conventions handled here: a URDF `continuous` joint is one angle θ in faultpid's q but two
coordinates (cos θ, sin θ) in Pinocchio's (nq = 2, nv = 1); the reduced model's joints are matched
by name to the JSON's `joints` (which must be the same names in the same order); damping is
Pinocchio's model.damping, which buildReducedModel keeps for the remaining joints.

Robots: example-robot-data's UR5, the Panda's arm chain (panda_link0 → panda_link8; the fingers are
outside it, locked and merged into the hand), the double pendulum (revolute and continuous
variants), and every examples/*.urdf of the project. The example-robot-data URDFs are read from the
installed package (it ships data only, no Python module), never copied into the repository; a
missing one fails the test.

The plant FMU itself is checked against the same oracle: its model-exchange derivatives for every
examples/*.toml robot and for the default build (the paper's closed form, against
examples/cylindrical.urdf), with actuator faults through a dense Fa.
"""

import concurrent.futures
import importlib.metadata
import json
import math
import os
import pathlib
import subprocess
import time
import warnings
import xml.etree.ElementTree as ET
from ctypes import POINTER, c_double
from dataclasses import dataclass, field

import numpy as np
import pytest

from fmu_helpers import Instance

with warnings.catch_warnings():  # pin 3.9 imports its hppfcl compatibility alias, which warns
    warnings.filterwarnings("ignore", message="Please update your 'hppfcl' imports", category=DeprecationWarning)
    import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parents[2]
TOL = 1e-10
N_STATES = 100
ERD_ROBOTS = "cmeel.prefix/share/example-robot-data/robots"


@dataclass
class Case:
    id: str
    urdf: str  # "erd:<path under example-robot-data's robots/>" or an absolute path
    base: str | None = None
    tip: str | None = None
    locked: dict = field(default_factory=dict)
    gravity: tuple | None = None
    relative: bool = False  # write the urdf path relative to the config file
    n_joints: int | None = None  # expected chain length, where known
    joint_type: str | None = None  # expected type of every chain joint, where known


ERD_CASES = [
    # The UR5 tree has several leaves (base, ee_link, tool0): a URDF tree needs its tip named.
    Case("ur5", "erd:ur_description/urdf/ur5_robot.urdf", tip="tool0", n_joints=6, joint_type="revolute"),
    Case("ur5-gravity", "erd:ur_description/urdf/ur5_robot.urdf", tip="tool0", gravity=(1.5, -2.0, -9.5), n_joints=6),
    # base below the root and tip above the leaf: shoulder_pan_joint (above base) and wrist_3_joint
    # (below tip) are held at 0 and merged into the universe and into wrist_2's body.
    Case("ur5-subchain", "erd:ur_description/urdf/ur5_robot.urdf", base="shoulder_link", tip="wrist_2_link",
         n_joints=4, joint_type="revolute"),
    Case("panda-arm", "erd:panda_description/urdf/panda.urdf", base="panda_link0", tip="panda_link8",
         locked={"panda_finger_joint1": 0.0}, n_joints=7, joint_type="revolute"),
    # Both fingers held open (finger_joint2 mimics finger_joint1 in the URDF; both are given, so the
    # mimic tag does not matter): their offset inertia is merged into joint 7's body.
    Case("panda-fingers-open", "erd:panda_description/urdf/panda.urdf", base="panda_link0", tip="panda_link8",
         locked={"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.03}, n_joints=7),
    # A locked joint inside the chain: held at its value, its subtree merged into joint 3's body.
    Case("panda-joint4-locked", "erd:panda_description/urdf/panda.urdf", base="panda_link0", tip="panda_link8",
         locked={"panda_joint4": -1.2}, n_joints=6),
    # Revolute joints with lower = upper = 0 (and effort = velocity = 0) in the URDF: sampled in ±π.
    Case("double-pendulum", "erd:double_pendulum_description/urdf/double_pendulum.urdf", relative=True,
         n_joints=2, joint_type="revolute"),
    Case("double-pendulum-continuous", "erd:double_pendulum_description/urdf/double_pendulum_continuous.urdf",
         n_joints=2, joint_type="continuous"),
]
PROJECT_CASES = [Case(f"examples/{p.name}", str(p)) for p in sorted((ROOT / "examples").glob("*.urdf"))]


def erd_urdf(rel):
    """Path of an example-robot-data URDF in the installed distribution (fails if absent)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.fail("example-robot-data is not installed: run scripts/setup-python.sh")
    path = pathlib.Path(dist.locate_file(f"{ERD_ROBOTS}/{rel}"))
    if not path.is_file():
        pytest.fail(f"example-robot-data {dist.version} has no {rel} (looked at {path})")
    return path


def resolve(case):
    return erd_urdf(case.urdf[4:]) if case.urdf.startswith("erd:") else pathlib.Path(case.urdf)


# ----------------------------------------------------------------------------------------------
# The URDF as written (independent of both Pinocchio and faultpid): joint attributes, link masses.


def urdf_facts(path):
    root = ET.parse(path).getroot()
    joints = {}
    for j in root.findall("joint"):
        limit, dyn, axis = j.find("limit"), j.find("dynamics"), j.find("axis")

        def attr(el, name):
            return None if el is None or el.get(name) is None else float(el.get(name))

        joints[j.get("name")] = {
            "type": j.get("type"),
            "axis": np.array([float(x) for x in (axis.get("xyz") if axis is not None else "1 0 0").split()]),
            "lower": attr(limit, "lower"),
            "upper": attr(limit, "upper"),
            "effort": attr(limit, "effort"),
            "velocity": attr(limit, "velocity"),
            "damping": attr(dyn, "damping") or 0.0,
            "friction": attr(dyn, "friction") or 0.0,
        }
    mass = sum(float(m.get("value")) for m in root.findall("link/inertial/mass"))
    return joints, mass


# ----------------------------------------------------------------------------------------------
# The reference model.


def chain_joints(model, base, tip):
    """Joint ids of the movable joints on the path base → tip of the full Pinocchio model."""

    def link_joint(name, what):
        if not model.existFrame(name, pin.BODY):
            pytest.fail(f"oracle: {what} link {name!r} is not in the URDF")
        return model.frames[model.getFrameId(name, pin.BODY)].parentJoint

    base_joint = 0 if base is None else link_joint(base, "base")
    if tip is None:
        if any(model.parents[i] != i - 1 for i in range(1, model.njoints)):
            pytest.fail("oracle: the URDF is a tree: the case needs a tip")
        tip_joint = model.njoints - 1
    else:
        tip_joint = link_joint(tip, "tip")
    path, j = [], tip_joint
    while j != base_joint:
        if j == 0:
            pytest.fail(f"oracle: base {base!r} is not an ancestor of tip {tip!r}")
        path.append(j)
        j = model.parents[j]
    return path[::-1]


def set_angle(model, q, joint_id, value):
    """Write one joint coordinate of faultpid (angle or length) into Pinocchio's q."""
    j = model.joints[joint_id]
    if j.nq == 2:  # continuous: (cos θ, sin θ)
        q[j.idx_q : j.idx_q + 2] = (math.cos(value), math.sin(value))
    else:
        assert j.nq == 1, f"joint {model.names[joint_id]}: nq = {j.nq}"
        q[j.idx_q] = value


class Reference:
    def __init__(self, case, urdf):
        full = pin.buildModelFromUrdf(str(urdf))
        chain = chain_joints(full, case.base, case.tip)
        for name in case.locked:
            assert full.existJointName(name), f"oracle: locked joint {name!r} is not in the URDF"
        lock = [i for i in range(1, full.njoints) if i not in chain or full.names[i] in case.locked]
        q_lock = pin.neutral(full)  # 0 for every revolute/prismatic/continuous joint
        for name, value in case.locked.items():
            set_angle(full, q_lock, full.getJointId(name), value)
        self.model = pin.buildReducedModel(full, lock, q_lock) if lock else full
        if case.gravity is not None:
            self.model.gravity = pin.Motion(np.array(case.gravity, dtype=float), np.zeros(3))
        self.data = self.model.createData()
        self.names = [self.model.names[i] for i in range(1, self.model.njoints)]
        self.nv = self.model.nv
        assert self.nv == len(self.names), "oracle: a chain joint with nv != 1"
        self.total_mass = pin.computeTotalMass(self.model, self.data)  # = data.mass[0]: joints 1.. only
        self.fixed_mass = self.model.inertias[0].mass  # what ended up rigidly attached to the universe
        self.urdf_joints, self.urdf_mass = urdf_facts(urdf)
        self.types = [self.urdf_joints[n]["type"] for n in self.names]

    def q_pin(self, q):
        qp = pin.neutral(self.model)
        for k, name in enumerate(self.names):
            set_angle(self.model, qp, self.model.getJointId(name), q[k])
        return qp

    def v_pin(self, v):
        """faultpid's order (self.names) to Pinocchio's velocity order (by name)."""
        vp = np.zeros(self.nv)
        for k, name in enumerate(self.names):
            vp[self.model.joints[self.model.getJointId(name)].idx_v] = v[k]
        return vp

    def from_pin(self, x):
        idx = [self.model.joints[self.model.getJointId(n)].idx_v for n in self.names]
        x = np.asarray(x)
        return x[np.ix_(idx, idx)] if x.ndim == 2 else x[idx]

    def dynamics(self, q, qdot, u):
        m, d = self.model, self.data
        qp, vp, up = self.q_pin(q), self.v_pin(qdot), self.v_pin(u)
        M = pin.crba(m, d, qp).copy()
        M = np.triu(M) + np.triu(M, 1).T
        nle = pin.nonLinearEffects(m, d, qp, vp).copy()
        g = pin.computeGeneralizedGravity(m, d, qp).copy()
        qddot = pin.aba(m, d, qp, vp, up - m.damping * vp).copy()
        # The oracle's own consistency: ABA = M⁻¹(u − nle − damping∘q̇).
        direct = np.linalg.solve(M, up - nle - m.damping * vp)
        assert np.max(np.abs(direct - qddot)) <= 1e-9 * max(1.0, np.max(np.abs(qddot)))
        return {k: self.from_pin(x) for k, x in (("M", M), ("nle", nle), ("g", g), ("qddot", qddot))}

    def sample(self, rng, n):
        """n states: q within the joint limits (±π if a joint has none or lower ≥ upper, or is
        continuous), q̇ within ± the velocity limit (2 rad/s or 0.5 m/s if none), u = g(q) plus up
        to ± 20 % of the effort limit (± max(0.5, ‖g(q)‖∞) if none): realistic joint torques."""
        m = self.model
        lo, hi, vmax, umax = [], [], [], []
        for name, typ in zip(self.names, self.types):
            j = m.joints[m.getJointId(name)]
            a, b = m.lowerPositionLimit[j.idx_q], m.upperPositionLimit[j.idx_q]
            if typ == "continuous" or not (np.isfinite(a) and np.isfinite(b) and a < b):
                a, b = -math.pi, math.pi
            lo.append(a)
            hi.append(b)
            v = m.velocityLimit[j.idx_v]
            vmax.append(v if np.isfinite(v) and v > 0 else (0.5 if typ == "prismatic" else 2.0))
            e = m.effortLimit[j.idx_v]
            umax.append(e if np.isfinite(e) and e > 0 else np.nan)
        states = []
        for _ in range(n):
            q = rng.uniform(lo, hi)
            qdot = rng.uniform(-1.0, 1.0, self.nv) * vmax
            g = self.from_pin(pin.computeGeneralizedGravity(m, self.data, self.q_pin(q)))
            scale = np.where(np.isnan(umax), max(0.5, np.max(np.abs(g))), 0.2 * np.asarray(umax))
            states.append((q, qdot, g + rng.uniform(-1.0, 1.0, self.nv) * scale))
        return states


# ----------------------------------------------------------------------------------------------
# faultpid


def toml_str(s):
    return json.dumps(str(s))  # a JSON string literal is a TOML basic string


def write_config(path, case, urdf):
    lines = ["[robot]", 'model = "urdf"']
    lines.append(f"urdf = {toml_str(os.path.relpath(urdf, path.parent) if case.relative else urdf)}")
    if case.base is not None:
        lines.append(f"base = {toml_str(case.base)}")
    if case.tip is not None:
        lines.append(f"tip = {toml_str(case.tip)}")
    if case.locked:
        lines.append("locked = { " + ", ".join(f"{toml_str(k)} = {float(v)!r}" for k, v in case.locked.items()) + " }")
    if case.gravity is not None:
        lines.append("gravity = [" + ", ".join(repr(float(x)) for x in case.gravity) + "]")
    path.write_text("\n".join(lines) + "\n")
    return path


def csv(x):
    return ",".join(repr(float(v)) for v in x)  # repr round-trips every f64 exactly


def run_robot(faultpid_bin, config, state=None):
    cmd = [str(faultpid_bin), "robot", "--config", str(config)]
    if state is not None:
        q, qdot, u = state
        # `--q=-0.5,…`: the = form keeps a leading minus from reading as a flag.
        cmd += [f"--q={csv(q)}", f"--qdot={csv(qdot)}", f"--u={csv(u)}"]
    cmd.append("--json")
    # cwd is the repository, not the config's folder: relative urdf paths must follow the config.
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=ROOT)
    if proc.returncode != 0:
        pytest.fail(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}")
    try:
        return json.loads(proc.stdout)
    except json.JSONDecodeError as e:
        pytest.fail(f"{' '.join(cmd)}: stdout is not JSON ({e}):\n{proc.stdout[:2000]}")


def rel_err(out, ref):
    out, ref = np.asarray(out, dtype=float), np.asarray(ref, dtype=float)
    assert out.shape == ref.shape, f"shape {out.shape}, Pinocchio's {ref.shape}"
    return float(np.max(np.abs(out - ref)) / max(1.0, np.max(np.abs(ref))))


def check_static(out, ref, case):
    """What does not depend on the state: joints, joint_details, bodies."""
    assert out["joints"] == ref.names, f"joints {out['joints']}, Pinocchio's reduced model {ref.names}"
    if case.n_joints is not None:
        assert len(out["joints"]) == case.n_joints
    if case.joint_type is not None:
        assert set(ref.types) == {case.joint_type}, ref.types
    details = out["joint_details"]
    assert [d["name"] for d in details] == ref.names
    for d in details:
        x = ref.urdf_joints[d["name"]]
        ctx = f"joint_details of {d['name']}"
        assert d["type"] == x["type"], ctx
        axis = np.asarray(d["axis"], dtype=float)
        assert np.allclose(axis / np.linalg.norm(axis), x["axis"] / np.linalg.norm(x["axis"]), rtol=0, atol=1e-12), ctx
        keys = ["effort", "velocity", "damping", "friction"] + ([] if x["type"] == "continuous" else ["lower", "upper"])
        # faultpid reads an all-zero <limit> (lower = upper = effort = velocity = 0) as "not given".
        unlimited = all(x[k] in (None, 0.0) for k in ("lower", "upper", "effort", "velocity"))
        for key in keys:
            if unlimited and key in ("lower", "upper", "effort", "velocity"):
                assert d[key] is None, (ctx, key, d[key])
            elif x[key] is not None:
                assert d[key] is not None and abs(float(d[key]) - x[key]) <= 1e-12 * max(1.0, abs(x[key])), (ctx, key, d[key], x[key])
    # The oracle's own consistency: Pinocchio's damping is the URDF's.
    assert np.allclose(ref.from_pin(ref.model.damping), [ref.urdf_joints[n]["damping"] for n in ref.names], rtol=0, atol=1e-15)
    # Pinocchio attributes every URDF mass to the universe (root link, locked subtrees of joints
    # hanging from it) or to a chain joint's body; faultpid's bodies are the latter.
    assert abs(ref.fixed_mass + ref.total_mass - ref.urdf_mass) <= 1e-12 * ref.urdf_mass
    masses = [float(b["mass"]) for b in out["bodies"]]
    assert abs(sum(masses) - ref.total_mass) <= TOL * max(1.0, ref.total_mass), (masses, ref.total_mass)


@pytest.mark.parametrize("case", ERD_CASES + PROJECT_CASES, ids=lambda c: c.id)
def test_robot_dynamics_match_pinocchio(faultpid_bin, tmp_path, case):
    urdf = resolve(case)
    ref = Reference(case, urdf)
    config = write_config(tmp_path / "robot.toml", case, urdf)
    rng = np.random.default_rng(20261216 + sum(map(ord, case.id)))
    states = ref.sample(rng, N_STATES)

    t0 = time.perf_counter()
    default = run_robot(faultpid_bin, config)  # no --q/--qdot/--u: checked at the state it reports
    with concurrent.futures.ThreadPoolExecutor(os.cpu_count() or 2) as pool:
        outs = list(pool.map(lambda s: run_robot(faultpid_bin, config, s), states))
    elapsed = time.perf_counter() - t0

    check_static(default, ref, case)
    worst = dict.fromkeys(("M", "nle", "g", "qddot"), (-1.0, "default"))
    runs = [("default", default, None)] + [(k, out, s) for k, (out, s) in enumerate(zip(outs, states))]
    for k, out, given in runs:
        q, qdot, u = (np.asarray(out[key], dtype=float) for key in ("q", "qdot", "u"))
        assert q.shape == qdot.shape == u.shape == (ref.nv,), f"state {k}: q, qdot, u lengths"
        if given is not None:
            for key, used, want in zip(("q", "qdot", "u"), (q, qdot, u), given):
                assert np.array_equal(used, want), f"state {k}: {key} used {used}, given {want}"
            assert out["joints"] == ref.names, f"state {k}: joints"
        expect = ref.dynamics(q, qdot, u)
        for key in worst:
            e = rel_err(out[key], expect[key])
            if e > worst[key][0]:
                worst[key] = (e, k)
    print(f"\n{case.id}: {len(runs)} faultpid processes in {elapsed:.2f} s ({1e3 * elapsed / len(runs):.1f} ms each); "
          + ", ".join(f"max rel err {key} {e:.1e} (state {k})" for key, (e, k) in worst.items()))
    for key, (e, k) in worst.items():
        assert e <= TOL, f"{key}: relative error {e:.3e} > {TOL} at state {k} ({'as reported' if k == 'default' else states[k]})"


# ----------------------------------------------------------------------------------------------
# Errors: a floating joint in the chain, a base or a tip that is not in the URDF.

INERTIAL = '<inertial><origin xyz="0 0 0.1"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'


def two_link_urdf(name, middle_joint="revolute"):
    limit = '<limit lower="-3" upper="3" effort="10" velocity="2"/>'
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base_link">{INERTIAL}</link>
  <joint name="mid_joint" type="{middle_joint}">
    <parent link="base_link"/><child link="link1"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>{limit if middle_joint == "revolute" else ""}
  </joint>
  <link name="link1">{INERTIAL}</link>
  <joint name="end_joint" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>{limit}
  </joint>
  <link name="link2">{INERTIAL}</link>
</robot>
"""


@pytest.mark.parametrize(
    "what, joint_type, base, tip, named",
    [
        ("floating joint in the chain", "floating", "base_link", "link2", "mid_joint"),
        ("missing base", "revolute", "no_such_base_link", "link2", "no_such_base_link"),
        ("missing tip", "revolute", "base_link", "no_such_tip_link", "no_such_tip_link"),
    ],
    ids=["floating", "missing-base", "missing-tip"],
)
def test_robot_rejects_bad_chain(faultpid_bin, tmp_path, what, joint_type, base, tip, named):
    urdf = tmp_path / f"bad_{joint_type}_arm.urdf"
    urdf.write_text(two_link_urdf(f"bad_{joint_type}_arm", joint_type))
    case = Case(what, str(urdf), base=base, tip=tip)
    if joint_type == "floating":  # the oracle agrees that the URDF itself is fine for Pinocchio
        assert pin.buildModelFromUrdf(str(urdf)).njoints == 3
    config = write_config(tmp_path / "robot.toml", case, urdf)
    proc = subprocess.run([str(faultpid_bin), "robot", "--config", str(config), "--json"],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    message = proc.stderr + proc.stdout
    print(f"\n{what}: exit {proc.returncode}: {proc.stderr.strip()}")
    assert proc.returncode != 0, f"{what}: exit 0, stdout {proc.stdout[:500]}"
    assert "panicked" not in proc.stderr, f"{what}: a panic, not an error message:\n{proc.stderr}"
    assert named in message, f"{what}: the message does not name {named!r}:\n{message}"
    assert urdf.name in message, f"{what}: the message does not name the file {urdf.name}:\n{message}"


# ----------------------------------------------------------------------------------------------
# The plant FMU's physics: its model-exchange derivatives against Pinocchio.


# (id, URDF, config): every example robot as `fmu build --config` packages it, and the default
# build (no config: the paper's closed-form robot) against its URDF transcription.
FMU_CASES = [(p.stem, p, ROOT / "examples" / f"{p.stem}.toml") for p in sorted((ROOT / "examples").glob("*.urdf"))]
FMU_CASES.append(("paper-closed-form", ROOT / "examples" / "cylindrical.urdf", None))


@pytest.mark.parametrize("name,urdf,config", FMU_CASES, ids=[c[0] for c in FMU_CASES])
def test_plant_fmu_derivatives_match_pinocchio(faultpid_bin, fmu_dir, tmp_path, name, urdf, config):
    """The FMUs link the core crate, so FMU-vs-engine agreement checks the FMI wrapping only; this
    checks the physics the plant FMU computes against Pinocchio, for each example robot (`faultpid fmu
    build --config examples/<robot>.toml`) and for the default build (the paper's closed-form
    cylindrical robot, against examples/cylindrical.urdf): at 20 random states, inputs u and actuator
    faults φa, with a dense actuator-fault matrix Fa set as a start value, the model-exchange
    derivatives are der(q) = q̇ and der(q̇) = pin.aba(q, q̇, u + Fa·φa − damping∘q̇), to the same
    1e-10 (relative to max(1, ‖q̈‖∞)) as the `faultpid robot` comparison above."""
    if config is None:
        out = fmu_dir
    else:
        assert config.is_file(), f"examples/{urdf.stem}.urdf has no {config.name}"
        out = tmp_path / "fmu"
        subprocess.run([str(faultpid_bin), "fmu", "build", "--config", str(config), "--out", str(out)],
                       check=True, capture_output=True, text=True, cwd=ROOT)
    ref = Reference(Case(urdf.stem, str(urdf)), urdf)
    n = ref.nv
    rng = np.random.default_rng(20261216)
    fa = rng.uniform(-0.5, 0.5, (n, n)) + np.eye(n)
    start = {f"Fa[{i + 1},{j + 1}]": float(fa[i, j]) for i in range(n) for j in range(n)}
    inst = Instance(out / "faultpid_plant.fmu", "ModelExchange").instantiate()
    names = lambda prefix: [f"{prefix}[{j}]" for j in range(1, n + 1)]  # noqa: E731
    states = names("q") + names("qdot")
    worst_q, worst_qddot = 0.0, 0.0
    try:
        inst.init(start=start)
        inst.fmu.enterContinuousTimeMode()
        for q, qdot, u in ref.sample(rng, 20):
            phi_a = rng.uniform(-1.0, 1.0, n) * max(1.0, float(np.max(np.abs(u)))) * 0.1
            x = np.ascontiguousarray(np.concatenate([q, qdot]), dtype=float)
            inst.fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), len(x))
            inst.set({**dict(zip(names("u"), u)), **dict(zip(names("phi_a"), phi_a))})
            der = np.array(inst.get([f"der({s})" for s in states]))
            expect = ref.dynamics(q, qdot, u + fa @ phi_a)["qddot"]
            worst_q = max(worst_q, float(np.max(np.abs(der[:n] - qdot))))
            worst_qddot = max(worst_qddot, rel_err(der[n:], expect))
    finally:
        inst.close()
    print(f"\n{name}: plant FMU (ME) vs Pinocchio at 20 states: max |der(q) − q̇| {worst_q:.1e}, "
          f"max rel err der(q̇) {worst_qddot:.1e}")
    assert worst_q == 0.0
    assert worst_qddot <= TOL
