"""The project's robots as MuJoCo models, and their dynamics beside robot-model's.

Needs only ``mujoco`` and ``numpy`` (and, for :func:`sim_model_eval`, the
workspace's ``sim`` binary): the model checks run without the ``nnrobot``
package.

- :func:`load_cylindrical`: ``python/models/cylindrical.xml``, the paper's
  cylindrical robot written as MJCF.
- :func:`load_ur5e`: the bundled UR5e, MuJoCo's own import of
  ``crates/robot-model/urdf/ur5e.urdf`` (MjSpec), with the simulation options
  and motors added (see the function).

Both return a :class:`MjRobot`: the model and the map between the project's
joint order and MuJoCo's ``qpos`` / ``qvel`` addresses (the cylinder's differ).
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

REPO = Path(__file__).resolve().parents[2]
MODELS = REPO / "python" / "models"
UR5E_URDF = REPO / "crates" / "robot-model" / "urdf" / "ur5e.urdf"

#: The project's joint order of each robot.
CYLINDRICAL_JOINTS = ("gamma", "psi", "z")
UR5E_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


@dataclass
class MjRobot:
    """A MuJoCo model with the project's joint order.

    ``qpos_adr[i]`` / ``dof_adr[i]`` are the ``qpos`` / ``qvel`` indices of the
    project's joint ``i``; the motors are declared in the project's order, so
    ``ctrl`` is the project's torque vector as it is. ``tool`` names the site
    at the project's tool point.
    """

    model: mujoco.MjModel
    joints: tuple
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    tool: str
    #: Links whose inertial frame had to be repaired after MuJoCo's import
    #: (empty on mujoco >= 3.14; see :func:`load_ur5e`).
    repaired: tuple = ()

    @property
    def dof(self) -> int:
        return len(self.joints)

    def set_state(self, data: mujoco.MjData, q, qd) -> None:
        data.qpos[self.qpos_adr] = q
        data.qvel[self.dof_adr] = qd

    def q(self, data: mujoco.MjData) -> np.ndarray:
        return data.qpos[self.qpos_adr]

    def qd(self, data: mujoco.MjData) -> np.ndarray:
        return data.qvel[self.dof_adr]

    def to_project(self, v: np.ndarray) -> np.ndarray:
        """A ``qvel``-indexed vector (or ``nv x nv`` matrix) in the project's order."""
        v = np.asarray(v)
        if v.ndim == 1:
            return v[self.dof_adr]
        return v[np.ix_(self.dof_adr, self.dof_adr)]


def _robot(model: mujoco.MjModel, joints, tool: str) -> MjRobot:
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints]
    if min(ids) < 0:
        raise ValueError(f"the model lacks a joint of {joints}")
    # Every joint here is a hinge or a slide: one qpos and one dof each.
    return MjRobot(
        model=model,
        joints=tuple(joints),
        qpos_adr=np.array([model.jnt_qposadr[i] for i in ids]),
        dof_adr=np.array([model.jnt_dofadr[i] for i in ids]),
        tool=tool,
    )


def load_cylindrical(path: str | os.PathLike | None = None) -> MjRobot:
    """``python/models/cylindrical.xml`` (qpos order psi, gamma, z; motors gamma, psi, z)."""
    model = mujoco.MjModel.from_xml_path(str(path or MODELS / "cylindrical.xml"))
    return _robot(model, CYLINDRICAL_JOINTS, "tool")


def load_ur5e(
    path: str | os.PathLike | None = None,
    *,
    timestep: float = 1e-4,
    fusestatic: bool = True,
    keep_effort_limits: bool = True,
    repair_inertial_frames: bool = True,
) -> MjRobot:
    """MuJoCo's import of the project's UR5e URDF, made a simulation model.

    The URDF is read by MuJoCo's own parser (``MjSpec.from_file``), with its
    URDF conventions (``docs/mujoco.md``): fixed joints fused into their parent
    (``fusestatic``, the URDF default: ``base_link`` into the world, ``tool0``
    into ``wrist_3_link``), position limits made ``limited`` hinges, ``effort``
    made the joint's actuator force range (kept unless
    ``keep_effort_limits=False``), ``velocity`` ignored, gravity MuJoCo's
    default 9.81 along -z, no armature, damping or friction loss (the file has
    no ``<dynamics>``). Added here, as nothing in a URDF says them: RK4 at
    ``timestep``, contacts off (the file has no geometry anyway), a motor of
    gear 1 on each joint in the project's order, and a site ``tool0`` at the
    origin of the link ``tool0`` (wrist_3_link's fixed child, 0.0996 m along
    its z axis).

    MuJoCo before 3.14.0 drops the rotation of a URDF inertial frame
    (``<inertial><origin rpy>``) when it compiles; the bodies whose compiled
    inertia is not the URDF's are then given their tensor in the body frame
    and the model compiled again (``MjRobot.repaired`` names them; empty on
    3.14 and later, where MuJoCo's import is right as it is). With
    ``repair_inertial_frames=False`` the import is kept as MuJoCo compiled it
    and ``repaired`` names the bodies that would have been repaired.
    """
    spec = mujoco.MjSpec.from_file(str(path or UR5E_URDF))
    spec.compiler.fusestatic = fusestatic
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    if not keep_effort_limits:
        for j in UR5E_JOINTS:
            spec.joint(j).actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
    for j in UR5E_JOINTS:
        a = spec.add_actuator()
        a.name = "u_" + j
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.target = j
        a.gear = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.gainprm[0] = 1.0
        a.biastype = mujoco.mjtBias.mjBIAS_NONE
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    tool = _urdf_fixed_child_origin(path or UR5E_URDF, "tool0")
    spec.body("wrist_3_link").add_site(name="tool0", pos=tool)
    model = spec.compile()
    repaired = _repair_inertial_frames(
        spec, model, path or UR5E_URDF, check_only=not repair_inertial_frames
    )
    if repaired and repair_inertial_frames:
        model = spec.compile()
        if _repair_inertial_frames(spec, model, path or UR5E_URDF, check_only=True):
            raise RuntimeError("the inertias still differ from the URDF's after the repair")
    robot = _robot(model, UR5E_JOINTS, "tool0")
    robot.repaired = tuple(repaired)
    return robot


def _rpy_matrix(rpy) -> np.ndarray:
    """URDF's roll-pitch-yaw: ``Rz(yaw) Ry(pitch) Rx(roll)`` (fixed axes x, y, z)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _quat_matrix(q) -> np.ndarray:
    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, np.asarray(q, dtype=float))
    return out.reshape(3, 3)


def urdf_inertials(path) -> dict:
    """Each link's ``<inertial>`` as ``(mass, com, I)`` in the link's frame:
    ``I = R I_urdf R^T`` with ``R`` the inertial origin's ``rpy``."""
    import xml.etree.ElementTree as ET

    out = {}
    for link in ET.parse(str(path)).getroot().iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        o = inertial.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        i = inertial.find("inertia")
        g = {k: float(i.get(k, "0")) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
        tensor = np.array(
            [[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]]
        )
        rot = _rpy_matrix(rpy)
        out[link.get("name")] = (
            float(inertial.find("mass").get("value")),
            np.array(xyz),
            rot @ tensor @ rot.T,
        )
    return out


def _repair_inertial_frames(spec, model, path, check_only: bool = False) -> list:
    """The links whose compiled inertia (in the body frame) is not the URDF's.

    MuJoCo before 3.14.0 compiles a URDF ``<inertial>`` without the rotation of
    its ``<origin rpy>`` (the tensor stays in the inertial frame's axes): on this
    UR5e the shoulder and both wrist-1/2 links, whose cylinders' axes the rpy
    turns. Each such body is given its tensor in the body frame (``fullinertia``,
    ``iquat`` the identity), which every version compiles the same way; with
    ``check_only`` nothing is changed.
    """
    bad = []
    for name, (mass, com, tensor) in urdf_inertials(path).items():
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid < 0 or mass == 0.0:
            continue  # fused into its parent, or massless
        rot = _quat_matrix(model.body_iquat[bid])
        compiled = rot @ np.diag(model.body_inertia[bid]) @ rot.T
        scale = np.max(np.abs(tensor))
        if (
            abs(model.body_mass[bid] - mass) <= 1e-12 * mass
            and np.max(np.abs(model.body_ipos[bid] - com)) <= 1e-12
            and np.max(np.abs(compiled - tensor)) <= 1e-9 * scale
        ):
            continue
        bad.append(name)
        if not check_only:
            body = spec.body(name)
            body.ipos = com
            body.iquat = [1.0, 0.0, 0.0, 0.0]
            body.fullinertia = [
                tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]
            ]
    return bad


def _urdf_fixed_child_origin(path, child: str) -> list:
    """The ``xyz`` of the fixed joint whose child is ``child`` (no rotation expected)."""
    import xml.etree.ElementTree as ET

    for j in ET.parse(str(path)).getroot().iter("joint"):
        c = j.find("child")
        if j.get("type") == "fixed" and c is not None and c.get("link") == child:
            o = j.find("origin")
            if o is not None and any(float(v) != 0.0 for v in o.get("rpy", "0 0 0").split()):
                raise ValueError(f"{child}: a rotated tool frame is not handled here")
            return [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
    raise ValueError(f"no fixed joint with child {child}")


def full_mass_matrix(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The dense ``M`` of the current ``qM`` (mujoco 3.x and 4.x signatures)."""
    out = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, out)  # mujoco >= 4
    except TypeError:
        mujoco.mj_fullM(model, out, data.qM)  # mujoco 3.x
    return out


def evaluate(robot: MjRobot, q, qd, qdd, u) -> dict:
    """MuJoCo's ``M``, bias ``qfrc_bias`` (= h + G), inverse dynamics of ``qdd``
    and forward dynamics of ``u`` at one state, all in the project's order."""
    m = robot.model
    d = mujoco.MjData(m)
    robot.set_state(d, q, qd)
    d.ctrl[:] = u
    mujoco.mj_forward(m, d)
    out = {
        "M": robot.to_project(full_mass_matrix(m, d)),
        "bias": robot.to_project(d.qfrc_bias.copy()),
        "qdd_fd": robot.to_project(d.qacc.copy()),
    }
    qacc = np.zeros(m.nv)
    qacc[robot.dof_adr] = qdd
    d.qacc[:] = qacc
    mujoco.mj_inverse(m, d)
    out["tau"] = robot.to_project(d.qfrc_inverse.copy())
    # Gravity alone: the bias at zero velocity.
    d0 = mujoco.MjData(m)
    robot.set_state(d0, q, np.zeros(robot.dof))
    mujoco.mj_forward(m, d0)
    out["G"] = robot.to_project(d0.qfrc_bias.copy())
    return out


def sim_binary() -> Path:
    """The workspace's ``sim`` tool: ``$NNROBOT_SIM``, else ``target/release/sim``,
    built by ``cargo build --release --locked -p sim-cli --bin sim`` if missing."""
    env = os.environ.get("NNROBOT_SIM")
    if env:
        return Path(env)
    path = REPO / "target" / "release" / "sim"
    if not path.is_file():
        cargo = shutil.which("cargo")
        if cargo is None:
            raise FileNotFoundError("no sim binary (target/release/sim) and no cargo to build it")
        subprocess.run(
            [cargo, "build", "--release", "--locked", "-p", "sim-cli", "--bin", "sim"], cwd=REPO, check=True
        )
    return path


def sim_model_eval(robot: str, states: np.ndarray) -> list:
    """``sim model <robot> --eval`` of the rows ``[q, qd, qdd, u]`` (project order)."""
    states = np.atleast_2d(np.asarray(states, dtype=float))
    n = states.shape[1] // 4
    header = [f"{k}{i}" for k in ("q", "qd", "qdd", "u") for i in range(n)]
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "states.csv"
        with open(f, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for row in states:
                w.writerow([repr(float(x)) for x in row])
        res = subprocess.run(
            [str(sim_binary()), "model", robot, "--eval", str(f)],
            check=True,
            capture_output=True,
            text=True,
        )
    rows = [json.loads(line) for line in res.stdout.splitlines() if line.strip()]
    for r in rows:
        r["M"] = np.array(r["M"]).reshape(n, n)
        for k in ("h", "G", "tau", "qdd_fd"):
            r[k] = np.array(r[k])
    return rows


def rel_diff(a, b) -> float:
    """``max |a - b| / max |b|`` over the entries (a matrix's or a vector's scale)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.max(np.abs(b))
    return float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a - b)))


def compare(name: str, robot: MjRobot, states: np.ndarray) -> dict:
    """The largest relative differences between MuJoCo and ``sim model`` at ``states``:
    per quantity, ``max over rows of max|mj - sim| / max|sim|`` (the row's scale)."""
    n = robot.dof
    worst = {"M": 0.0, "bias": 0.0, "G": 0.0, "tau": 0.0, "qdd_fd": 0.0}
    for row, ref in zip(states, sim_model_eval(name, states)):
        q, qd, qdd, u = (row[i * n : (i + 1) * n] for i in range(4))
        mj = evaluate(robot, q, qd, qdd, u)
        pairs = {
            "M": (mj["M"], ref["M"]),
            "bias": (mj["bias"], ref["h"] + ref["G"]),
            "G": (mj["G"], ref["G"]),
            "tau": (mj["tau"], ref["tau"]),
            "qdd_fd": (mj["qdd_fd"], ref["qdd_fd"]),
        }
        for k, (a, b) in pairs.items():
            worst[k] = max(worst[k], rel_diff(a, b))
    return worst


def random_states(rng: np.random.Generator, n: int, lo, hi, rate: float = 2.0) -> np.ndarray:
    """``n`` rows ``[q, qd, qdd, u]``: ``q`` uniform in ``[lo, hi]``, the rest normal."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    dof = lo.size
    q = rng.uniform(lo, hi, size=(n, dof))
    qd = rate * rng.standard_normal((n, dof))
    qdd = 5.0 * rng.standard_normal((n, dof))
    u = 5.0 * rng.standard_normal((n, dof))
    return np.hstack([q, qd, qdd, u])


if __name__ == "__main__":
    rng = np.random.default_rng(1)
    cyl = compare(
        "cylindrical",
        load_cylindrical(),
        random_states(rng, 200, [0.05, -np.pi, -1.5], [0.6, np.pi, 1.5]),
    )
    print("cylindrical:", {k: f"{v:.2e}" for k, v in cyl.items()})
    ur = compare("ur5e", load_ur5e(), random_states(rng, 200, [-np.pi] * 6, [np.pi] * 6))
    print("ur5e:       ", {k: f"{v:.2e}" for k, v in ur.items()})
