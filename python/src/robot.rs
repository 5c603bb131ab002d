//! The robot models of `robot-model` (the cylindrical robot, the two-link
//! arm, any URDF arm), their dynamics and kinematics, on NumPy arrays.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use robot_model::faer::Mat;
use robot_model::urdf::{UrdfRobot, bundled};
use robot_model::{
    CylindricalParams, CylindricalRobot, DynamicsWorkspace, Elbow, JointKind, Kinematics,
    LinkMassModel, RobotDynamics, TwoLinkParams, TwoLinkPlanar,
};
use sim::robot::AnyRobot;

use crate::convert::{array1, array2, read_vec};
use crate::errors::{ModelError, arg_error, model_error};
use crate::scenario::Scenario;

/// A robot model: joints, dynamics `M(q) qdd + C(q, qd) qd + G(q) = u` and
/// kinematics `p = f(q)`.
///
/// Made by `Robot.cylindrical(...)` (the paper's R2P robot), `Robot.two_link(...)`,
/// `Robot.from_urdf(path, tool=None)`, `Robot.bundled("ur5e")` or
/// `Robot.from_scenario(...)`. Every vector argument has shape `(dof,)`
/// (`p` of the inverse kinematics `(task_dim,)`) and finite entries
/// (float64 arrays are read in place; integer arrays and lists are
/// converted; anything else raises ValueError naming the argument and the
/// shape); every result is a new float64 array. Parameters that a model
/// refuses raise ModelError naming the parameter (or the URDF link or
/// joint).
#[pyclass(module = "nnrobot")]
pub struct Robot {
    robot: AnyRobot,
    ws: DynamicsWorkspace,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    out: Vec<f64>,
    p: Vec<f64>,
}

impl Robot {
    /// Wrap `robot` with its buffers.
    pub(crate) fn new(robot: AnyRobot) -> Self {
        let n = RobotDynamics::dof(&robot);
        let m = robot.task_dim();
        Self {
            ws: DynamicsWorkspace::for_robot(&robot),
            a: vec![0.0; n],
            b: vec![0.0; n],
            c: vec![0.0; n],
            out: vec![0.0; n],
            p: vec![0.0; m],
            robot,
        }
    }

    fn n(&self) -> usize {
        self.a.len()
    }

    /// The square matrix `f` writes, as a new array.
    fn square<'py>(
        &self,
        py: Python<'py>,
        f: impl FnOnce(&AnyRobot, &mut Mat<f64>),
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.n();
        let mut m = Mat::<f64>::zeros(n, n);
        f(&self.robot, &mut m);
        let data = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| m[(i, j)])
            .collect();
        array2(py, n, n, data)
    }
}

fn urdf(result: Result<UrdfRobot, robot_model::ModelError>, g: Option<f64>) -> PyResult<Robot> {
    let mut r = result.map_err(|e| model_error(&e))?;
    if let Some(g) = g {
        r = r.with_gravity(g).map_err(|e| model_error(&e))?;
    }
    Ok(Robot::new(AnyRobot::from(r)))
}

#[pymethods]
impl Robot {
    /// The cylindrical R2P robot of the paper (`q = [gamma, psi, z]`: reach
    /// in m, swing in rad, stroke in m); the defaults are the paper's
    /// Table 1 (masses kg, lengths m, `g` m/s^2 along `-z`).
    #[staticmethod]
    #[pyo3(signature = (*, m_r=1.0, m_b=2.0, l=0.5, r_b=0.1, g=9.8, min_radius=0.1, reach_max=1.0))]
    #[allow(clippy::too_many_arguments)]
    fn cylindrical(
        m_r: f64,
        m_b: f64,
        l: f64,
        r_b: f64,
        g: f64,
        min_radius: f64,
        reach_max: f64,
    ) -> PyResult<Self> {
        let params = CylindricalParams {
            m_r,
            m_b,
            l,
            r_b,
            g,
            min_radius,
            reach_max,
        };
        let r = CylindricalRobot::new(params).map_err(|e| model_error(&e))?;
        Ok(Self::new(AnyRobot::Cylindrical(r)))
    }

    /// The two-link planar arm (`q = [q1, q2]`, rad; gravity `g` along `-y`).
    /// `mass_model` is `"uniform_rod"` or `"point_mass"`, `elbow` (the
    /// inverse kinematics' branch) `"down"` or `"up"`; inverse kinematics
    /// refuses points with `|sin q2| < min_abs_sin_q2`.
    #[staticmethod]
    #[pyo3(signature = (*, m1=1.0, m2=1.0, l1=0.5, l2=0.5, g=9.8, mass_model="uniform_rod", min_abs_sin_q2=1e-3, elbow="down"))]
    #[allow(clippy::too_many_arguments)]
    fn two_link(
        m1: f64,
        m2: f64,
        l1: f64,
        l2: f64,
        g: f64,
        mass_model: &str,
        min_abs_sin_q2: f64,
        elbow: &str,
    ) -> PyResult<Self> {
        let mass_model = match mass_model {
            "uniform_rod" => LinkMassModel::UniformRod,
            "point_mass" => LinkMassModel::PointMass,
            other => {
                return Err(ModelError::new_err(format!(
                    "mass_model must be \"uniform_rod\" or \"point_mass\", got {other:?}"
                )));
            }
        };
        let elbow = match elbow {
            "down" => Elbow::Down,
            "up" => Elbow::Up,
            other => {
                return Err(ModelError::new_err(format!(
                    "elbow must be \"down\" or \"up\", got {other:?}"
                )));
            }
        };
        let params = TwoLinkParams {
            m1,
            m2,
            l1,
            l2,
            g,
            mass_model,
            min_abs_sin_q2,
        };
        let r = TwoLinkPlanar::new(params, elbow).map_err(|e| model_error(&e))?;
        Ok(Self::new(AnyRobot::TwoLink(r)))
    }

    /// A serial arm from a URDF file: the chain from the root to the `tool`
    /// link (the only leaf if None), under gravity `g` (m/s^2 along `-z`;
    /// None keeps robot-model's default, 9.81). Raises ModelError for a file
    /// that cannot be read or a model that is refused.
    #[staticmethod]
    #[pyo3(signature = (path, tool=None, *, g=None))]
    fn from_urdf(path: PathBuf, tool: Option<&str>, g: Option<f64>) -> PyResult<Self> {
        urdf(UrdfRobot::from_urdf_file(&path, tool), g)
    }

    /// A serial arm from URDF text (as `from_urdf`).
    #[staticmethod]
    #[pyo3(signature = (xml, tool=None, *, g=None))]
    fn from_urdf_string(xml: &str, tool: Option<&str>, g: Option<f64>) -> PyResult<Self> {
        urdf(UrdfRobot::from_urdf_str(xml, tool), g)
    }

    /// A URDF model shipped with robot-model: `"ur5e"` (tool link `tool0`),
    /// `"cylindrical"` or `"two_link"` (see `Robot.bundled_names()`).
    #[staticmethod]
    #[pyo3(signature = (name, tool=None, *, g=None))]
    fn bundled(name: &str, tool: Option<&str>, g: Option<f64>) -> PyResult<Self> {
        let xml = bundled::get(name).ok_or_else(|| {
            ModelError::new_err(format!(
                "no bundled URDF model {name:?} (bundled: {})",
                bundled::NAMES.join(", ")
            ))
        })?;
        urdf(UrdfRobot::from_urdf_str(xml, tool), g)
    }

    /// The names `Robot.bundled` takes.
    #[staticmethod]
    fn bundled_names() -> Vec<&'static str> {
        bundled::NAMES.to_vec()
    }

    /// The plant's robot of `scenario` (a built-in name, a path or an
    /// `nnrobot.Scenario`, with the CLI's edits) at the start of the run.
    #[staticmethod]
    #[pyo3(signature = (scenario, *, controller=None, duration=None, set=None))]
    fn from_scenario(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&str>,
        duration: Option<f64>,
        set: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let s = Scenario::from_arg(scenario, controller, duration, set)?;
        s.get().with_built(|b| Self::new(b.plant.robot().clone()))
    }

    /// The robot in a few words.
    #[getter]
    fn description(&self) -> String {
        self.robot.description()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.n()
    }

    /// Dimension of the task-space point `p = fk(q)`.
    #[getter]
    fn task_dim(&self) -> usize {
        self.p.len()
    }

    /// The joint names, in state order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.robot
            .joints()
            .iter()
            .map(|j| j.name().to_string())
            .collect()
    }

    /// Each joint's kind: `"revolute"` (rad, N m) or `"prismatic"` (m, N).
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        self.robot
            .joints()
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// The task-space axis names (e.g. `["x", "y", "z"]`).
    #[getter]
    fn axis_names(&self) -> Vec<String> {
        self.robot
            .axis_names()
            .iter()
            .map(|a| a.to_string())
            .collect()
    }

    /// The mass matrix `M(q)`, shape `(dof, dof)`.
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        read_vec("q", q, &mut self.a)?;
        let q = self.a.clone();
        self.square(py, |r, m| r.mass_matrix(&q, m.as_mut()))
    }

    /// The Coriolis matrix `C(q, qd)` (Christoffel form: `Mdot - 2C` is
    /// skew-symmetric), shape `(dof, dof)`.
    fn coriolis_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        read_vec("q", q, &mut self.a)?;
        read_vec("qd", qd, &mut self.b)?;
        let (q, qd) = (self.a.clone(), self.b.clone());
        self.square(py, |r, m| r.coriolis_matrix(&q, &qd, m.as_mut()))
    }

    /// The Coriolis/centrifugal vector `h(q, qd) = C(q, qd) qd`.
    fn h<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vec("q", q, &mut self.a)?;
        read_vec("qd", qd, &mut self.b)?;
        self.robot.h(&self.a, &self.b, &mut self.out);
        Ok(array1(py, &self.out))
    }

    /// The gravity vector `G(q)`.
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vec("q", q, &mut self.a)?;
        self.robot.gravity(&self.a, &mut self.out);
        Ok(array1(py, &self.out))
    }

    /// Inverse dynamics: `u = M(q) qdd + h(q, qd) + G(q)`.
    fn inverse_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vec("q", q, &mut self.a)?;
        read_vec("qd", qd, &mut self.b)?;
        read_vec("qdd", qdd, &mut self.c)?;
        self.robot
            .inverse_dynamics(&self.a, &self.b, &self.c, &mut self.ws, &mut self.out);
        Ok(array1(py, &self.out))
    }

    /// Forward dynamics: `qdd = M(q)^-1 (u - h(q, qd) - G(q))`, the
    /// function the plant integrates (the same code, so the same bits).
    fn forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vec("q", q, &mut self.a)?;
        read_vec("qd", qd, &mut self.b)?;
        read_vec("u", u, &mut self.c)?;
        self.robot
            .forward_dynamics(&self.a, &self.b, &self.c, &mut self.ws, &mut self.out);
        Ok(array1(py, &self.out))
    }

    /// Kinetic energy `1/2 qd^T M(q) qd` (J).
    fn kinetic_energy(&mut self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<f64> {
        read_vec("q", q, &mut self.a)?;
        read_vec("qd", qd, &mut self.b)?;
        Ok(self.robot.kinetic_energy(&self.a, &self.b))
    }

    /// Potential energy `V(q)`, with `G = dV/dq` (J).
    fn potential_energy(&mut self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        read_vec("q", q, &mut self.a)?;
        Ok(self.robot.potential_energy(&self.a))
    }

    /// `(M_min, M_max)`: bounds on the eigenvalues of `M(q)` over every
    /// configuration the model admits (paper Prop. I).
    fn mass_bounds(&self) -> (f64, f64) {
        self.robot.mass_bounds()
    }

    /// Forward kinematics `p = f(q)`, shape `(task_dim,)`.
    fn fk<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vec("q", q, &mut self.a)?;
        self.robot.forward_kinematics(&self.a, &mut self.p);
        Ok(array1(py, &self.p))
    }

    /// The task Jacobian `J(q) = df/dq`, shape `(task_dim, dof)`.
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        read_vec("q", q, &mut self.a)?;
        let (m, n) = (self.p.len(), self.n());
        let mut j = Mat::<f64>::zeros(m, n);
        self.robot.jacobian(&self.a, j.as_mut());
        let data = (0..m)
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .map(|(r, c)| j[(r, c)])
            .collect();
        array2(py, m, n, data)
    }

    /// Inverse kinematics of the position `p` (shape `(task_dim,)`): a `q`
    /// with `fk(q) = p`. Closed form for the cylindrical robot and the
    /// two-link arm (its `elbow` branch); damped least squares for a URDF
    /// arm, from `q_near` when given (else from the middle of the joint
    /// limits, then from restarts). Raises ModelError for a point the model
    /// cannot reach (or, for the closed forms, too close to a singularity).
    #[pyo3(signature = (p, *, q_near=None))]
    fn ik<'py>(
        &mut self,
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
        q_near: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.p.len();
        let zero = vec![0.0; m];
        let (q, _, _) = self.solve_ik(p, None, None, q_near, &zero)?;
        Ok(array1(py, &q))
    }

    /// Inverse kinematics with rates: `(q, qd, qdd)` for the task-space
    /// position `p`, velocity `pd` and acceleration `pdd` (each of shape
    /// `(task_dim,)`): `fk(q) = p`, `J qd = pd`, `J qdd = pdd - Jdot qd`
    /// (minimum-norm solutions for a redundant URDF arm). Errors as `ik`.
    #[pyo3(signature = (p, pd, pdd, *, q_near=None))]
    #[allow(clippy::type_complexity)]
    fn ik_with_rates<'py>(
        &mut self,
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
        pd: &Bound<'py, PyAny>,
        pdd: &Bound<'py, PyAny>,
        q_near: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let zero = vec![0.0; self.p.len()];
        let (q, qd, qdd) = self.solve_ik(p, Some(pd), Some(pdd), q_near, &zero)?;
        Ok((array1(py, &q), array1(py, &qd), array1(py, &qdd)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({}: joints {:?})",
            self.robot.description(),
            self.joint_names()
        )
    }
}

impl Robot {
    /// The inverse kinematics of `p` (with rates `pd`, `pdd`, zero when
    /// None), from `q_near` when given.
    #[allow(clippy::type_complexity)]
    fn solve_ik(
        &self,
        p: &Bound<'_, PyAny>,
        pd: Option<&Bound<'_, PyAny>>,
        pdd: Option<&Bound<'_, PyAny>>,
        q_near: Option<&Bound<'_, PyAny>>,
        zero: &[f64],
    ) -> PyResult<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let (m, n) = (self.p.len(), self.n());
        let mut pv = vec![0.0; m];
        read_vec("p", p, &mut pv)?;
        let read_rate = |name: &str, v: Option<&Bound<'_, PyAny>>| -> PyResult<Vec<f64>> {
            let mut out = zero.to_vec();
            if let Some(v) = v {
                read_vec(name, v, &mut out)?;
            }
            Ok(out)
        };
        let pd = read_rate("pd", pd)?;
        let pdd = read_rate("pdd", pdd)?;
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let result = match q_near {
            Some(start) => {
                let mut s = vec![0.0; n];
                read_vec("q_near", start, &mut s)?;
                self.robot
                    .inverse_kinematics_near(&s, &pv, &pd, &pdd, &mut q, &mut qd, &mut qdd)
            }
            None => self
                .robot
                .inverse_kinematics(&pv, &pd, &pdd, &mut q, &mut qd, &mut qdd),
        };
        result.map_err(|e| model_error(&e))?;
        if let Some((i, v)) = q
            .iter()
            .chain(&qd)
            .chain(&qdd)
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(arg_error(
                "p",
                format!("the inverse kinematics gave a non-finite value ({v} at {i})"),
            ));
        }
        Ok((q, qd, qdd))
    }
}
