//! Python bindings of `hfm-core` (module `hfm._hfm`, re-exported by the
//! `hfm` package). Thin: every function builds the core's options, runs the
//! core with the GIL released, and hands the results back as numpy arrays.
//! Units are SI throughout; start angles of the analysis functions are in
//! degrees, as at the CLI edge.

mod analysis;
mod files;
mod fit;
mod pivot;
mod plan;
mod reach_batch;
mod shards;
mod studies;

use hfm_core::analysis::{
    run_reach, trace, CyclePath, ReachOptions, ReachResult, ReachSpec, TraceOptions,
};
use hfm_core::control::montecarlo::RunPart;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::results::{
    monte_carlo_merged, monte_carlo_part, run_control, run_monte_carlo,
};
use hfm_core::control::spec::{ControlSpec, FeedForward, MonteCarloSpec};
use hfm_core::{Error, Method, Scenario, SolverOptions, State, Stop};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    _hfm,
    Unreachable,
    PyException,
    "No torque in the range brings the TCP through the target; `args[0]` is the \
     reason, `nearest` the nearest point found (a dict or None)."
);

/// The core's error as a Python exception: bad input is a `ValueError`,
/// a failed integration a `RuntimeError`; the message is the library's.
fn py_err(e: Error) -> PyErr {
    if is_runtime(&e) {
        PyRuntimeError::new_err(e.to_string())
    } else {
        PyValueError::new_err(e.to_string())
    }
}

/// Whether the core's error is a failed computation (not bad input).
fn is_runtime(e: &Error) -> bool {
    !e.is_input()
}

/// A float or a sequence of floats.
fn float_list(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    if let Ok(v) = obj.extract::<f64>() {
        return Ok(vec![v]);
    }
    obj.extract::<Vec<f64>>()
        .map_err(|_| PyValueError::new_err(format!("{name}: expected a float or a list of floats")))
}

fn solver_options(rtol: Option<f64>, atol: Option<f64>, method: &str) -> PyResult<SolverOptions> {
    let Some(method) = Method::from_name(method) else {
        let names: Vec<String> = Method::ALL
            .iter()
            .map(|m| format!("'{}'", m.name()))
            .collect();
        return Err(PyValueError::new_err(format!(
            "method = {method:?}: must be one of {}",
            names.join(", ")
        )));
    };
    let mut o = SolverOptions {
        method,
        ..Default::default()
    };
    if let Some(v) = rtol {
        o.tol.rtol = v;
    }
    if let Some(v) = atol {
        o.tol.atol = v;
    }
    o.validate().map_err(py_err)?;
    Ok(o)
}

/// Rest starts with all links at each angle (deg).
fn starts_deg(chain: &hfm_core::Chain, degrees: &[f64]) -> PyResult<Vec<State>> {
    if degrees.is_empty() {
        return Err(PyValueError::new_err(
            "starts_deg: at least one start is needed",
        ));
    }
    degrees
        .iter()
        .map(|&d| {
            if d.is_finite() {
                Ok(State::straight(chain.links(), d.to_radians()))
            } else {
                Err(PyValueError::new_err(format!(
                    "starts_deg: {d} deg is not a finite angle"
                )))
            }
        })
        .collect()
}

/// A planar chain of rigid links swung by a motor at joint 1, among round
/// pegs if `obstacles` lists any (`(x, y, radius)`, m).
#[pyclass(frozen, module = "hfm")]
pub struct Chain {
    params: hfm_core::ChainParams,
    chain: hfm_core::Chain,
}

impl Chain {
    /// The pegs (none for a free chain).
    pub(crate) fn pegs(&self) -> &[hfm_core::contact::Peg] {
        self.chain.obstacles().map_or(&[], |o| &o.pegs)
    }

    /// An error unless the chain is free of pegs: for the functions that do
    /// not take them yet (as the CLI's commands).
    pub(crate) fn free_only(&self, function: &str) -> PyResult<()> {
        if self.chain.obstacles().is_none() {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "obstacles: {function}() does not take pegs yet (simulate, first_cycle, \
                 sweep, coverage, reach, control, montecarlo, pivot and export do)"
            )))
        }
    }
}

#[pymethods]
impl Chain {
    #[new]
    #[pyo3(signature = (links=3, length=None, mass=None, damping=None, mass_at=0.5, rod_inertia=false,
                        obstacles=None, link_radius=None, contact_stiffness=None, restitution=None,
                        friction=None, stiction_speed=None, stiffness=None, rest_angle=None,
                        axial_stiffness=None, axial_damping=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        links: usize,
        length: Option<&Bound<'_, PyAny>>,
        mass: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        mass_at: f64,
        rod_inertia: bool,
        obstacles: Option<Vec<(f64, f64, f64)>>,
        link_radius: Option<f64>,
        contact_stiffness: Option<f64>,
        restitution: Option<f64>,
        friction: Option<f64>,
        stiction_speed: Option<f64>,
        stiffness: Option<&Bound<'_, PyAny>>,
        rest_angle: Option<&Bound<'_, PyAny>>,
        axial_stiffness: Option<&Bound<'_, PyAny>>,
        axial_damping: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut p = hfm_core::ChainParams {
            links,
            mass_at,
            rod_inertia,
            ..Default::default()
        };
        if let Some(v) = length {
            p.length = float_list(v, "length")?;
        }
        if let Some(v) = mass {
            p.mass = float_list(v, "mass")?;
        }
        if let Some(v) = damping {
            p.damping = float_list(v, "damping")?;
        }
        if let Some(v) = stiffness {
            p.stiffness = float_list(v, "stiffness")?;
        }
        if let Some(v) = rest_angle {
            p.rest_angle = float_list(v, "rest_angle")?;
        }
        if let Some(v) = axial_stiffness {
            p.axial_stiffness = float_list(v, "axial_stiffness")?;
        }
        if let Some(v) = axial_damping {
            p.axial_damping = float_list(v, "axial_damping")?;
        }
        let pegs: Vec<hfm_core::contact::Peg> = obstacles
            .unwrap_or_default()
            .into_iter()
            .map(|(x, y, r)| hfm_core::contact::Peg::new(x, y, r))
            .collect();
        let d = hfm_core::contact::ContactModel::default();
        let contact = hfm_core::contact::ContactModel {
            stiffness: contact_stiffness.unwrap_or(d.stiffness),
            restitution: restitution.unwrap_or(d.restitution),
            link_radius: link_radius.unwrap_or(d.link_radius),
            friction: friction.unwrap_or(d.friction),
            stiction_speed: stiction_speed.unwrap_or(d.stiction_speed),
        };
        // Extensible links (axial_stiffness): simulate, first_cycle, sweep,
        // coverage, reach and export take them; the others refuse them (the rigid
        // simulator does), as the CLI's commands.
        let chain = hfm_core::Chain::new_with_axial(&p)
            .and_then(|c| c.with_obstacles(&pegs, contact))
            .map_err(py_err)?;
        Ok(Self { params: p, chain })
    }

    /// The pegs, `(x, y, radius)` in m.
    #[getter]
    fn obstacles(&self) -> Vec<(f64, f64, f64)> {
        self.pegs().iter().map(|p| (p.x, p.y, p.radius)).collect()
    }

    /// Number of links N.
    #[getter]
    fn links(&self) -> usize {
        self.chain.links()
    }
    /// Link lengths, m (one per link).
    #[getter]
    fn length(&self) -> Vec<f64> {
        self.chain.lengths().to_vec()
    }
    /// Link masses, kg.
    #[getter]
    fn mass(&self) -> Vec<f64> {
        self.chain.masses().to_vec()
    }
    /// Joint damping, N m s/rad.
    #[getter]
    fn damping(&self) -> Vec<f64> {
        self.chain.damping().to_vec()
    }
    /// Rotational inertia of each link about its mass point, kg m^2.
    #[getter]
    fn inertia(&self) -> Vec<f64> {
        self.chain.inertias().to_vec()
    }
    /// Position of the point mass along each link, fraction of its length.
    #[getter]
    fn mass_at(&self) -> f64 {
        self.chain.mass_at()
    }
    /// Whether links carry a uniform rod's inertia.
    #[getter]
    fn rod_inertia(&self) -> bool {
        self.params.rod_inertia
    }
    /// Axial stiffness of extensible links, N/m (empty: rigid links).
    #[getter]
    fn axial_stiffness(&self) -> Vec<f64> {
        self.chain
            .axial()
            .map_or(Vec::new(), |a| a.stiffness().to_vec())
    }
    /// Axial damping of extensible links, N s/m (empty: rigid links).
    #[getter]
    fn axial_damping(&self) -> Vec<f64> {
        self.chain
            .axial()
            .map_or(Vec::new(), |a| a.damping().to_vec())
    }
    /// Radius of the ideal workspace (sum of the lengths), m.
    #[getter]
    fn reach(&self) -> f64 {
        self.chain.reach()
    }
    /// Total mass, kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.chain.total_mass()
    }

    fn __repr__(&self) -> String {
        format!(
            "Chain(links={}, length={:?}, mass={:?}, damping={:?}, mass_at={:?}, rod_inertia={}{})",
            self.chain.links(),
            self.chain.lengths(),
            self.chain.masses(),
            self.chain.damping(),
            self.chain.mass_at(),
            if self.params.rod_inertia {
                "True"
            } else {
                "False"
            },
            if self.pegs().is_empty() {
                String::new()
            } else {
                format!(", obstacles={:?}", self.obstacles())
            },
        )
    }
}

fn arr<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// One run at a constant torque; the columns of the CLI's CSV as arrays.
#[pyfunction]
#[pyo3(signature = (chain, torque=0.05, duration=0.5, theta0=None, omega0=None,
                    sample_interval=1e-3, rtol=None, atol=None, method="auto"))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    chain: &Chain,
    torque: f64,
    duration: f64,
    theta0: Option<&Bound<'py, PyAny>>,
    omega0: Option<&Bound<'py, PyAny>>,
    sample_interval: f64,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = Scenario {
        chain: chain.params.clone(),
        theta0: theta0.map_or(Ok(vec![0.0]), |v| float_list(v, "theta0"))?,
        omega0: omega0.map_or(Ok(vec![0.0]), |v| float_list(v, "omega0"))?,
        torque,
        stop: Stop::Duration { duration },
        sample_interval,
        solver: solver_options(rtol, atol, method)?,
        obstacles: chain.pegs().to_vec(),
        contact: chain
            .chain
            .obstacles()
            .map_or_else(Default::default, |o| o.contact),
        plan: None,
    };
    let n = chain.chain.links();
    if chain.chain.axial().is_some() {
        return simulate_extensible(py, &scenario, n);
    }
    #[derive(Default)]
    struct Cols {
        t: Vec<f64>,
        x: Vec<f64>,
        y: Vec<f64>,
        r: Vec<f64>,
        phi: Vec<f64>,
        theta: Vec<f64>,
        omega: Vec<f64>,
        tau: Vec<f64>,
        energy: Vec<f64>,
        contacts: Vec<f64>,
        max_normal_force: Vec<f64>,
    }
    let (c, summary) = py
        .detach(|| {
            let mut c = Cols::default();
            // The same values, computed the same way, as hfm_io::CsvWriter::push.
            let summary = hfm_core::run(&scenario, |chain, s| {
                let [x, y] = s.tcp(chain);
                c.t.push(s.t);
                c.x.push(x);
                c.y.push(y);
                c.r.push(x.hypot(y));
                c.phi.push(s.phi);
                c.theta.extend_from_slice(&s.y[..n]);
                c.omega.extend_from_slice(&s.y[n..]);
                c.tau.push(s.torque);
                c.energy.push(s.energy(chain));
                if let Some(k) = s.contact {
                    c.contacts.push(k.contacts as f64);
                    c.max_normal_force.push(k.max_force);
                }
            });
            summary.map(|s| (c, s))
        })
        .map_err(py_err)?;
    let rows = c.t.len();
    let d = PyDict::new(py);
    d.set_item("t", arr(py, c.t))?;
    d.set_item("x", arr(py, c.x))?;
    d.set_item("y", arr(py, c.y))?;
    d.set_item("r", arr(py, c.r))?;
    d.set_item("phi", arr(py, c.phi))?;
    d.set_item("theta", arr(py, c.theta).reshape([rows, n])?)?;
    d.set_item("omega", arr(py, c.omega).reshape([rows, n])?)?;
    d.set_item("tau", arr(py, c.tau))?;
    d.set_item("energy", arr(py, c.energy))?;
    if !chain.pegs().is_empty() {
        d.set_item("contacts", arr(py, c.contacts))?;
        d.set_item("max_normal_force", arr(py, c.max_normal_force))?;
        d.set_item("contact_summary", to_py(py, &summary.contacts)?)?;
    }
    d.set_item("method", summary.method)?;
    d.set_item("steps", summary.stats.steps)?;
    Ok(d)
}

/// [`simulate`] of extensible links: the columns of the CLI's CSV
/// (`s` and `sdot`, rows x N, besides `theta` and `omega`).
fn simulate_extensible<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    n: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let mut cols: [Vec<f64>; 10] = Default::default();
    let summary = py
        .detach(|| {
            // The same values, computed the same way, as
            // hfm_io::CsvWriter::push_extensible.
            hfm_core::extensible::run(scenario, |ext, s| {
                let [x, y] = s.tcp(ext);
                for (c, v) in cols[..5].iter_mut().zip([s.t, x, y, x.hypot(y), s.phi]) {
                    c.push(v);
                }
                for (k, c) in cols[5..9].iter_mut().enumerate() {
                    c.extend_from_slice(&s.y[k * n..(k + 1) * n]);
                }
                cols[9].push(s.energy(ext));
            })
        })
        .map_err(py_err)?;
    let rows = cols[0].len();
    let d = PyDict::new(py);
    let [t, x, y, r, phi, theta, s, omega, sdot, energy] = cols;
    for (k, v) in [("t", t), ("x", x), ("y", y), ("r", r), ("phi", phi)] {
        d.set_item(k, arr(py, v))?;
    }
    for (k, v) in [("theta", theta), ("s", s), ("omega", omega), ("sdot", sdot)] {
        d.set_item(k, arr(py, v).reshape([rows, n])?)?;
    }
    d.set_item("tau", arr(py, vec![scenario.torque; rows]))?;
    d.set_item("energy", arr(py, energy))?;
    d.set_item("method", summary.method)?;
    d.set_item("steps", summary.stats.steps)?;
    Ok(d)
}

fn trace_options(
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    max_duration: f64,
) -> PyResult<TraceOptions> {
    Ok(TraceOptions {
        solver: solver_options(rtol, atol, method)?,
        max_duration,
        ..Default::default()
    })
}

fn path_dict<'py>(py: Python<'py>, p: CyclePath) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("torque", p.torque)?;
    d.set_item("cycle_time", p.end_time())?;
    d.set_item("completed", p.completed)?;
    let m = p.min_radius();
    let mr = PyDict::new(py);
    for (k, v) in [
        ("r", m.r),
        ("t", m.t),
        ("phi", m.phi),
        ("x", m.x),
        ("y", m.y),
    ] {
        mr.set_item(k, v)?;
    }
    d.set_item("min_radius", mr)?;
    d.set_item("t", arr(py, p.t))?;
    d.set_item("x", arr(py, p.x))?;
    d.set_item("y", arr(py, p.y))?;
    d.set_item("phi", arr(py, p.phi))?;
    Ok(d)
}

/// The first-cycle TCP path at a constant torque.
#[pyfunction]
#[pyo3(signature = (chain, torque, theta0=None, max_duration=600.0, rtol=None, atol=None, method="auto"))]
#[allow(clippy::too_many_arguments)]
fn first_cycle<'py>(
    py: Python<'py>,
    chain: &Chain,
    torque: f64,
    theta0: Option<&Bound<'py, PyAny>>,
    max_duration: f64,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let theta0 = theta0.map_or(Ok(vec![0.0]), |v| float_list(v, "theta0"))?;
    let start = State::from_lists(chain.chain.links(), &theta0, &[0.0]).map_err(py_err)?;
    let opts = trace_options(rtol, atol, method, max_duration)?;
    let c = &chain.chain;
    let path = py
        .detach(|| trace(c, &start, torque, &opts))
        .map_err(py_err)?;
    path_dict(py, path)
}

/// The spec of a reach search for `target` (m): the keywords
/// `(torque_range, max_duration, grid)` (`None`: the default) and the solver.
pub(crate) fn reach_spec(
    target: [f64; 2],
    (torque_range, max_duration, grid): (Option<(f64, f64)>, Option<f64>, Option<usize>),
    solver: SolverOptions,
) -> ReachSpec {
    let mut spec = ReachSpec::new(target);
    let o = &mut spec.options;
    o.torque_range = torque_range.unwrap_or(o.torque_range);
    o.solver = solver;
    o.max_duration = max_duration.unwrap_or(o.max_duration);
    o.grid = grid.unwrap_or(o.grid);
    spec
}

/// The torques whose first-cycle path passes through `target`.
#[pyfunction]
#[pyo3(signature = (chain, target, torque_range=None, starts_deg=vec![0.0],
                    max_duration=None, rtol=None, atol=None, method="auto", grid=None))]
#[allow(clippy::too_many_arguments)]
fn reach<'py>(
    py: Python<'py>,
    chain: &Chain,
    target: (f64, f64),
    torque_range: Option<(f64, f64)>,
    starts_deg: Vec<f64>,
    max_duration: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    grid: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let c = &chain.chain;
    let starts = self::starts_deg(c, &starts_deg)?;
    let search = (torque_range, max_duration, grid);
    let spec = reach_spec(
        [target.0, target.1],
        search,
        solver_options(rtol, atol, method)?,
    );
    let run = py.detach(|| run_reach(c, &starts, &spec)).map_err(py_err)?;
    match run.result {
        ReachResult::Reached(solutions) => {
            let out = PyList::empty(py);
            for s in solutions {
                let d = PyDict::new(py);
                d.set_item("start", starts_deg[s.start])?;
                d.set_item("start_index", s.start)?;
                d.set_item("torque", s.torque)?;
                d.set_item("time", s.time)?;
                d.set_item("phi", s.phi)?;
                d.set_item("distance", s.distance)?;
                out.append(d)?;
            }
            Ok(out)
        }
        ReachResult::Unreachable { reason, nearest } => {
            let err = Unreachable::new_err(reason);
            let near = match nearest {
                Some(n) => {
                    let d = PyDict::new(py);
                    d.set_item("start", starts_deg.get(n.start).copied())?;
                    d.set_item("start_index", n.start)?;
                    d.set_item("torque", n.torque)?;
                    d.set_item("point", (n.point[0], n.point[1]))?;
                    d.set_item("distance", n.distance)?;
                    d.into_any()
                }
                None => py.None().into_bound(py),
            };
            err.value(py).setattr("nearest", near)?;
            Err(err)
        }
    }
}

/// The independent check of a torque for a target (`hfm reach --verify`):
/// the first cycle traced again at rtol = atol = 1e-12 with samples 2e-6 m
/// apart, and the smallest distance from the target to it.
#[pyfunction]
#[pyo3(signature = (chain, target, torque, start_deg=0.0, method="dop853", max_duration=None))]
fn verify<'py>(
    py: Python<'py>,
    chain: &Chain,
    target: (f64, f64),
    torque: f64,
    start_deg: f64,
    method: &str,
    max_duration: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = &chain.chain;
    let start = self::starts_deg(c, &[start_deg])?.remove(0);
    let solver = solver_options(None, None, method)?;
    let cap = max_duration.unwrap_or(ReachOptions::default().max_duration);
    let v = py
        .detach(|| {
            hfm_core::analysis::verify::verify(
                c,
                &start,
                torque,
                [target.0, target.1],
                (solver.method, &SolverOptions::default(), cap),
            )
        })
        .map_err(py_err)?;
    to_py(py, &v)
}

/// A serde value as the Python object `json.loads` makes of it: the same
/// keys and numbers as the CLI's `--json` (NaN and missing values are None).
fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The core's control spec from keyword arguments: `None` keeps the spec's
/// default (the CLI's), `uncertainty` gives the defaults of the noise.
#[allow(clippy::too_many_arguments)]
fn control_spec(
    torque: Option<f64>,
    target: Option<(f64, f64)>,
    desired_torque: Option<f64>,
    gains: (Option<f64>, Option<f64>, Option<f64>),
    rate: Option<f64>,
    tau_max: Option<f64>,
    (param_error, noise, uncertainty): (Option<f64>, Option<f64>, Uncertainty),
    seed: Option<u64>,
    watch_deg: Option<f64>,
) -> PyResult<ControlSpec> {
    let mut spec = ControlSpec::default();
    spec.feed_forward = match (target, torque) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "torque and target: give one (the target's torque comes from the reach solver)",
            ))
        }
        (Some((x, y)), None) => FeedForward::Target([x, y]),
        (None, Some(t)) => FeedForward::Torque(t),
        (None, None) => spec.feed_forward,
    };
    spec.desired_torque = desired_torque;
    let g = &mut spec.gains;
    (g.kp, g.ki, g.kd) = (
        gains.0.unwrap_or(g.kp),
        gains.1.unwrap_or(g.ki),
        gains.2.unwrap_or(g.kd),
    );
    let lo = &mut spec.loop_options;
    lo.rate = rate.unwrap_or(lo.rate);
    lo.tau_max = tau_max.unwrap_or(lo.tau_max);
    spec.uncertainty = with_noise(uncertainty, param_error, noise);
    spec.seed = seed.unwrap_or(spec.seed);
    if let Some(w) = watch_deg {
        spec.watch_angle = w.to_radians();
    }
    // run_control and run_monte_carlo validate it before any work.
    Ok(spec)
}

/// `base` with the keyword arguments `param_error` and `noise` (which sets
/// the torque and the measurement noise, as the CLI's `--noise`); `None`
/// keeps `base`'s.
pub(crate) fn with_noise(
    base: Uncertainty,
    param_error: Option<f64>,
    noise: Option<f64>,
) -> Uncertainty {
    let mut u = base;
    u.param_error = param_error.unwrap_or(u.param_error);
    if let Some(n) = noise {
        (u.torque_noise, u.measurement_noise) = (n, n);
    }
    u
}

/// The exception of a target no torque reaches, with the nearest point found.
fn unreachable_err(py: Python<'_>, u: hfm_core::control::spec::Unreachable) -> PyErr {
    let e = Unreachable::new_err(u.reason.clone());
    let nearest = u.nearest.as_ref().and_then(|n| to_py(py, n).ok());
    if let Err(set) = e.value(py).setattr("nearest", nearest) {
        return set;
    }
    e
}

/// The closed loop (radial PID, paper Sec. IV) beside the open loop under the
/// same perturbed plant and noise, from all links at 0 deg at rest; the
/// defaults are the CLI's (`hfm control`), `None` keeps them.
#[pyfunction]
#[pyo3(signature = (chain, torque=None, target=None, desired_torque=None, kp=None, ki=None,
                    kd=None, rate=None, tau_max=None, param_error=None, noise=None, seed=None,
                    watch_deg=None, plan=None))]
#[allow(clippy::too_many_arguments)]
fn control<'py>(
    py: Python<'py>,
    chain: &Chain,
    torque: Option<f64>,
    target: Option<(f64, f64)>,
    desired_torque: Option<f64>,
    kp: Option<f64>,
    ki: Option<f64>,
    kd: Option<f64>,
    rate: Option<f64>,
    tau_max: Option<f64>,
    param_error: Option<f64>,
    noise: Option<f64>,
    seed: Option<u64>,
    watch_deg: Option<f64>,
    plan: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = &chain.chain;
    let spec = control_spec(
        torque,
        target,
        desired_torque,
        (kp, ki, kd),
        rate,
        tau_max,
        (param_error, noise, Uncertainty::default()),
        seed,
        watch_deg,
    )?;
    let start = State::straight(c.links(), 0.0);
    if let Some(path) = plan {
        return control_plan(py, c, &start, &path, target, torque, desired_torque, &spec);
    }
    let run = py
        .detach(|| run_control(c, &start, &spec))
        .map_err(py_err)?
        .map_err(|u| unreachable_err(py, u))?;
    let d = PyDict::new(py);
    d.set_item("feed_forward_torque", run.prepared.tau0)?;
    d.set_item("desired_torque", run.prepared.desired)?;
    d.set_item("watch_deg", run.prepared.watch.to_degrees())?;
    d.set_item("closed", to_py(py, &run.closed)?)?;
    d.set_item("open", to_py(py, &run.open)?)?;
    d.set_item("error_ratio_open_closed", run.error_ratio_open_closed)?;
    let ticks = &run.outcome.closed_record.ticks;
    d.set_item("t", arr(py, ticks.iter().map(|k| k.t).collect()))?;
    d.set_item("r", arr(py, ticks.iter().map(|k| k.r).collect()))?;
    d.set_item("phi", arr(py, ticks.iter().map(|k| k.phi).collect()))?;
    d.set_item("tau", arr(py, ticks.iter().map(|k| k.command).collect()))?;
    d.set_item(
        "r_desired",
        arr(
            py,
            ticks
                .iter()
                .map(|k| k.r_desired.unwrap_or(f64::NAN))
                .collect(),
        ),
    )?;
    Ok(d)
}

/// `control(plan=FILE)`: the plan as the feed-forward through `target`,
/// closed loop beside open loop (`hfm control --plan`).
#[allow(clippy::too_many_arguments)]
fn control_plan<'py>(
    py: Python<'py>,
    c: &hfm_core::Chain,
    start: &State,
    path: &std::path::Path,
    target: Option<(f64, f64)>,
    torque: Option<f64>,
    desired_torque: Option<f64>,
    spec: &ControlSpec,
) -> PyResult<Bound<'py, PyDict>> {
    use hfm_core::control::plan::{plan_pair, PlanMonteCarloSpec};
    let Some((x, y)) = target else {
        return Err(PyValueError::new_err(
            "plan: give the plan's target (target=(x, y), m)",
        ));
    };
    if torque.is_some() || desired_torque.is_some() {
        return Err(PyValueError::new_err(
            "plan: the plan is the feed-forward (leave out torque and desired_torque)",
        ));
    }
    let plan = hfm_io::plan::load_plan(path).map_err(crate::files::io_err)?;
    let mc = PlanMonteCarloSpec::of_control(spec);
    let pair = py
        .detach(|| plan_pair(c, start, &plan, [x, y], &mc))
        .map_err(py_err)?;
    let d = to_py(py, &pair.figures())?.cast_into::<PyDict>()?;
    d.set_item("plant_masses", pair.plant.masses().to_vec())?;
    d.set_item("plant_damping", pair.plant.damping().to_vec())?;
    let ticks = &pair.closed.record.ticks;
    d.set_item("t", arr(py, ticks.iter().map(|k| k.t).collect()))?;
    d.set_item("r", arr(py, ticks.iter().map(|k| k.r).collect()))?;
    d.set_item("tau", arr(py, ticks.iter().map(|k| k.command).collect()))?;
    Ok(d)
}

/// Monte-Carlo spread of the TCP over repeated runs with parameter error and
/// noise (paper Sec. VI), closed loop by default as in `hfm montecarlo`:
/// per polar angle the spread sqrt(var x + var y), m; `None` keeps the CLI's
/// default. `shard=(i, n)` computes only the runs k with k % n == i and
/// returns them as a part (a plain dict, that of an `hfm montecarlo --shard`
/// part file); `parts=[...]` (every shard's part once) merges them into the
/// dict the whole call returns, bit for bit (`hfm.distributed` maps the
/// shards over Dask, Ray or local processes).
#[pyfunction]
#[pyo3(signature = (chain, torque=None, target=None, runs=None, seed=None, param_error=None,
                    noise=None, closed=None, desired_torque=None, kp=None, ki=None, kd=None,
                    phi_step_deg=None, shard=None, parts=None))]
#[allow(clippy::too_many_arguments)]
fn montecarlo<'py>(
    py: Python<'py>,
    chain: &Chain,
    torque: Option<f64>,
    target: Option<(f64, f64)>,
    runs: Option<usize>,
    seed: Option<u64>,
    param_error: Option<f64>,
    noise: Option<f64>,
    closed: Option<bool>,
    desired_torque: Option<f64>,
    kp: Option<f64>,
    ki: Option<f64>,
    kd: Option<f64>,
    phi_step_deg: Option<f64>,
    shard: Option<(usize, usize)>,
    parts: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = &chain.chain;
    let spec = control_spec(
        torque,
        target,
        desired_torque,
        (kp, ki, kd),
        None,
        None,
        (param_error, noise, MonteCarloSpec::uncertainty()),
        seed,
        None,
    )?;
    let dflt = MonteCarloSpec::default();
    let mc = MonteCarloSpec {
        runs: runs.unwrap_or(dflt.runs),
        closed: closed.unwrap_or(dflt.closed),
        phi_step_deg: phi_step_deg.unwrap_or(dflt.phi_step_deg),
    };
    mc.validate().map_err(py_err)?;
    let start = State::straight(c.links(), 0.0);
    let study = shards::study_of(&(c, &start, &spec, &mc));
    let run = match shards::request(shard, parts)? {
        shards::Request::Shard(s) => {
            let part = py
                .detach(|| monte_carlo_part(c, &start, &spec, &mc, s))
                .map_err(py_err)?
                .map_err(|u| unreachable_err(py, u))?;
            return shards::part_to_py(py, "montecarlo", study, s, mc.runs, part);
        }
        shards::Request::Parts(parts) => {
            let runs: Vec<RunPart> = shards::items_of(py, parts, "montecarlo", &study)?;
            py.detach(|| monte_carlo_merged(c, &start, &spec, &mc, runs))
        }
        shards::Request::Whole => py.detach(|| run_monte_carlo(c, &start, &spec, &mc)),
    };
    let run = run.map_err(py_err)?.map_err(|u| unreachable_err(py, u))?;
    let bands = &run.bands;
    let d = PyDict::new(py);
    d.set_item(
        "phi_deg",
        arr(py, bands.phi.iter().map(|p| p.to_degrees()).collect()),
    )?;
    d.set_item("spread", arr(py, bands.spread.clone()))?;
    d.set_item("max_spread", bands.max_spread)?;
    d.set_item("mean_spread", bands.mean_spread)?;
    d.set_item("feed_forward_torque", run.prepared.tau0)?;
    d.set_item("summary", to_py(py, &run.spread)?)?;
    d.set_item(
        "convergence_angle_deg",
        to_py(py, &run.convergence_angle_deg)?,
    )?;
    d.set_item("miss_distance", to_py(py, &run.miss_distance)?)?;
    d.set_item("approach", to_py(py, &run.approach)?)?;
    Ok(d.into_any())
}

#[pymodule]
fn _hfm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Chain>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(first_cycle, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::coverage, m)?)?;
    m.add_function(wrap_pyfunction!(reach, m)?)?;
    m.add_function(wrap_pyfunction!(reach_batch::reach_batch, m)?)?;
    m.add_function(wrap_pyfunction!(control, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(pivot::pivot, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan_coverage, m)?)?;
    m.add_function(wrap_pyfunction!(fit::identify, m)?)?;
    m.add_function(wrap_pyfunction!(studies::paper, m)?)?;
    m.add_function(wrap_pyfunction!(studies::converge, m)?)?;
    m.add_function(wrap_pyfunction!(studies::design, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(files::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(files::export, m)?)?;
    m.add("Unreachable", m.py().get_type::<Unreachable>())?;
    Ok(())
}
