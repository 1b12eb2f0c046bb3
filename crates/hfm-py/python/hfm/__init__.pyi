"""hfm: simulation of single-actuator hyper-flexible manipulators (SI units)."""
import os

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

FloatOrList = Union[float, Sequence[float]]
Array = npt.NDArray[np.float64]

__version__: str

class Unreachable(Exception):
    """No torque in the range brings the TCP through the target.

    ``args[0]`` is the reason; ``nearest`` the nearest point found on the
    traced paths (keys ``start``, ``start_index``, ``torque``, ``point``,
    ``distance``) or ``None``.
    """

    nearest: Optional[Dict[str, Any]]

class Chain:
    """A planar chain of rigid, massless links with point masses, swung in
    the horizontal plane by a motor at joint 1 (defaults: the paper's rig).

    Lists hold one value (all links) or one per link. Raises ``ValueError``
    naming the bad field.

    ``stiffness`` (N m/rad) puts torsional springs in the joints, on the
    relative angles, with rest angles ``rest_angle`` (rad, default 0): one
    value for every passive joint (2..N) or one per joint, the motor shaft
    first (the CLI's ``--stiffness``, ``--rest-angle``).

    ``obstacles`` lists round pegs ``(x, y, radius)`` in m that the links
    touch and wrap around (the CLI's ``--obstacle``); ``link_radius`` (m),
    ``contact_stiffness`` (N/m, default 1e7), ``restitution`` (in
    [0.1353, 1), default 0.1353), ``friction`` (Coulomb coefficient, default
    0: frictionless) and ``stiction_speed`` (m/s, default 1e-4: a contact
    inside the friction cone creeps below it) set the contact law. Every
    function that simulates takes the pegs (``simulate``, ``first_cycle``,
    ``sweep``, ``coverage``, ``reach``, ``control``, ``montecarlo``,
    ``pivot``, ``export``); ``identify`` and ``paper`` refuse them.
    """

    def __init__(
        self,
        links: int = 3,
        length: Optional[FloatOrList] = 0.06,
        mass: Optional[FloatOrList] = 0.013,
        damping: Optional[FloatOrList] = 1.5e-4,
        mass_at: float = 0.5,
        rod_inertia: bool = False,
        obstacles: Optional[List[Tuple[float, float, float]]] = None,
        link_radius: Optional[float] = None,
        contact_stiffness: Optional[float] = None,
        restitution: Optional[float] = None,
        friction: Optional[float] = None,
        stiction_speed: Optional[float] = None,
        stiffness: Optional[FloatOrList] = None,
        rest_angle: Optional[FloatOrList] = None,
    ) -> None: ...
    @property
    def obstacles(self) -> List[Tuple[float, float, float]]:
        """The pegs, (x, y, radius) in m."""
    @property
    def links(self) -> int:
        """Number of links N."""
    @property
    def length(self) -> List[float]:
        """Link lengths, m."""
    @property
    def mass(self) -> List[float]:
        """Link masses, kg."""
    @property
    def damping(self) -> List[float]:
        """Joint damping, N m s/rad (joint 1: the motor shaft)."""
    @property
    def inertia(self) -> List[float]:
        """Rotational inertia of each link about its mass point, kg m^2."""
    @property
    def mass_at(self) -> float:
        """Position of the point mass along each link, fraction of its length."""
    @property
    def rod_inertia(self) -> bool:
        """Whether each link carries a uniform rod's inertia m L^2 / 12."""
    @property
    def reach(self) -> float:
        """Radius of the ideal workspace (sum of the lengths), m."""
    @property
    def total_mass(self) -> float:
        """Total mass, kg."""

class SimulateResult(TypedDict):
    t: Array
    """Time, s (samples k * sample_interval, and the end)."""
    x: Array
    """TCP x, m."""
    y: Array
    """TCP y, m."""
    r: Array
    """TCP radius, m."""
    phi: Array
    """TCP polar angle swept since the start, rad."""
    theta: Array
    """Absolute link angles, rad, shape (n_samples, N)."""
    omega: Array
    """Link rates, rad/s, shape (n_samples, N)."""
    tau: Array
    """Motor torque, N m."""
    energy: Array
    """Kinetic energy, J."""
    method: str
    """Integration method at the end of the run."""
    steps: int
    """Accepted integration steps."""

def simulate(
    chain: Chain,
    torque: float = 0.05,
    duration: float = 0.5,
    theta0: Optional[FloatOrList] = 0.0,
    omega0: Optional[FloatOrList] = 0.0,
    sample_interval: float = 1e-3,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: str = "auto",
) -> SimulateResult:
    """One run at a constant motor torque (N m, positive counter-clockwise).

    Returns the columns of ``hfm simulate``'s CSV as numpy arrays, bit for bit
    the same values. ``theta0`` (rad, from -y) and ``omega0`` (rad/s) hold one
    value or one per link. ``method``: 'auto', 'dop853', 'sdirk4', 'esdirk5',
    'rk4'.
    The GIL is released while the core runs.
    """

class MinRadius(TypedDict):
    r: float
    t: float
    phi: float
    x: float
    y: float

class PathResult(TypedDict):
    torque: float
    """Motor torque, N m."""
    cycle_time: float
    """End of the first cycle (or of max_duration), s."""
    completed: bool
    """Whether the first cycle completed within max_duration."""
    min_radius: MinRadius
    """Smallest TCP radius (m) and where (t s, phi rad, x, y m)."""
    t: Array
    x: Array
    y: Array
    phi: Array

def first_cycle(
    chain: Chain,
    torque: float,
    theta0: Optional[FloatOrList] = 0.0,
    max_duration: float = 600.0,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: str = "auto",
) -> PathResult:
    """The TCP path from rest at ``theta0`` (rad) until its polar angle has
    advanced by 2 pi in the direction of the (non-zero) torque."""

class SweepPath(TypedDict):
    torque: float
    """Motor torque, N m."""
    start: int
    """Index into ``starts``."""
    cycle_time: float
    """End of the first cycle (or of ``duration``), s."""
    completed: bool
    samples: int
    min_radius: Dict[str, float]
    """Smallest TCP radius: ``r``, ``t``, ``phi``, ``phi_deg``, ``x``, ``y``."""
    t: Array
    x: Array
    y: Array
    phi: Array
    """Polar angle swept since the start, rad."""

class SweepResult(TypedDict):
    paths: List[SweepPath]
    crossings: List[Dict[str, Any]]
    """Each adjacent pair's first crossing: ``start``, ``torques``, ``phi``
    (rad) and ``phi_deg`` (None: never in the cycle)."""
    non_intersecting_window: Dict[str, Any]
    """``from_deg``, ``to_deg``, ``to_rad``, ``limited_by_crossing``, ``pairs``."""
    torques: List[float]
    starts: List[Dict[str, Any]]
    """``index``, ``angle_deg``, ``theta0`` (rad), ``omega0`` (rad/s)."""
    crossing_noise: float
    """Noise threshold of the crossing analysis, m."""
    spec: Dict[str, Any]
    """The core's ``SweepSpec`` that ran (as in a TOML or JSON spec file)."""

def sweep(
    chain: Chain,
    torques: Optional[Sequence[float]] = None,
    torque_range: Optional[Tuple[float, float]] = None,
    count: Optional[int] = None,
    spacing: Optional[str] = None,
    starts_deg: Optional[Sequence[float]] = None,
    duration: Optional[float] = None,
    max_duration: Optional[float] = None,
    max_spacing: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: Optional[str] = None,
) -> SweepResult:
    """A family of first-cycle paths from rest starts (all links at each
    angle of ``starts_deg``, deg) and where adjacent paths cross, as ``hfm
    sweep --json`` reports it: ``torques`` (N m) or ``torque_range`` with
    ``count`` and ``spacing`` ('lin' or 'log'); ``duration`` (s) traces for
    that long instead of one cycle. ``None`` keeps the default of ``hfm
    sweep`` (the core's ``SweepSpec``). Traced in parallel with the GIL
    released."""

class CoverageResult(TypedDict):
    sets: List[Dict[str, Any]]
    """Per start set: ``starts_deg``, ``coverage`` (0..1) and ``per_start``
    (``start``, ``angle_deg``, ``coverage``)."""
    grid: int
    cell_size: float
    """m."""
    disk_radius: float
    """Radius of the ideal workspace, m."""
    torques_evaluated: int
    """Distinct torques traced."""
    torques: List[float]
    converged: bool
    symmetry: bool
    method: str
    method_description: str
    starts: List[Dict[str, Any]]
    """The distinct starts: ``index``, ``angle_deg``, ``theta0``, ``omega0``."""
    raster_set: int
    """Index of the set the rasters show (the last)."""
    raster: npt.NDArray[np.bool_]
    """grid x grid; row j is y from the bottom, column i x from the left."""
    polar_raster: npt.NDArray[np.bool_]
    """radii x angles (from -y, counter-clockwise)."""
    spec: Dict[str, Any]
    """The core's ``CoverageSpec`` that ran."""

def coverage(
    chain: Chain,
    start_sets_deg: Optional[Sequence[Sequence[float]]] = None,
    torque_range: Optional[Tuple[float, float]] = None,
    torques: Optional[Sequence[float]] = None,
    grid: Optional[int] = None,
    tolerance_cells: Optional[float] = None,
    max_torques: Optional[int] = None,
    max_duration: Optional[float] = None,
    polar_size: Optional[Tuple[int, int]] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: Optional[str] = None,
) -> CoverageResult:
    """Coverage of the ideal workspace by the reachable sets of each start
    set (lists of angles, deg) under every torque of ``torque_range`` (N m)
    or only the listed ``torques``, as ``hfm workspace --json`` reports it.
    ``None`` keeps the default of ``hfm workspace`` (the core's
    ``CoverageSpec``: the three start sets of Fig. 4)."""

class ReachSolution(TypedDict):
    start: float
    """Start angle, deg."""
    start_index: int
    torque: float
    """Motor torque, N m."""
    time: float
    """Time of arrival, s."""
    phi: float
    """Polar angle swept at arrival, rad."""
    distance: float
    """Radial miss, m."""

def reach(
    chain: Chain,
    target: Tuple[float, float],
    torque_range: Tuple[float, float] = (-0.3, 0.3),
    starts_deg: Sequence[float] = [0.0],
    max_duration: float = 600.0,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: str = "auto",
    grid: int = 24,
) -> List[ReachSolution]:
    """The torques whose first-cycle path passes through ``target`` (m).

    ``grid``: torques per sign in the bracketing grid. Among pegs
    (``Chain(obstacles=...)``) the nearest approach of each path is
    bracketed instead of its radius at the target's polar angle, and
    ``distance`` is that of the nearest approach. Raises
    :class:`Unreachable` when none in the range does.
    """


def reach_batch(
    chain: Chain,
    targets: Sequence[Sequence[float]],
    torque_range: Tuple[float, float] = (-0.3, 0.3),
    starts_deg: Sequence[float] = [0.0],
    max_duration: float = 600.0,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: str = "auto",
    grid: int = 24,
    shard: Optional[Tuple[int, int]] = None,
    parts: Optional[Sequence[Dict[str, Any]]] = None,
) -> Dict[str, Any]:
    """Every target (m) searched as :func:`reach` searches one: ``rows`` (one
    dict per target, the columns of ``hfm reach --targets -o``), ``count``,
    ``reached``. ``shard=(i, n)`` returns the part of targets k with
    ``k % n == i`` as a plain dict; ``parts=[...]`` merges them into the
    whole batch, bit for bit."""


def pivot(
    chain: Chain,
    target: Tuple[float, float],
    runs: int = 50,
    seed: int = 0,
    param_error: float = 0.05,
    noise: float = 0.02,
    torque_range: Tuple[float, float] = (-0.3, 0.3),
    grid: int = 24,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    method: str = "auto",
    search: Optional[Tuple[float, float, float, float]] = None,
    search_step: float = 0.02,
    peg_radius: float = 0.005,
) -> Dict[str, Any]:
    """Does a pivot reduce the uncertainty? As ``hfm pivot``.

    The free chain's earliest torque through ``target`` (m) against the
    earliest torque whose path touches one of the chain's pegs before it,
    each in the same open-loop Monte Carlo (``runs`` runs, ``param_error``,
    ``noise``, ``seed``). With ``search=(x0, x1, y0, y1)`` (m): one peg of
    ``peg_radius`` at each position of a grid of ``search_step`` over that
    rectangle. Returns ``hfm pivot --json``'s ``comparison`` (without
    ``search``) or ``search``.
    """


def control(
    chain: Chain,
    torque: float | None = None,
    target: tuple[float, float] | None = None,
    desired_torque: float | None = None,
    kp: float | None = None,
    ki: float | None = None,
    kd: float | None = None,
    rate: float | None = None,
    tau_max: float | None = None,
    param_error: float | None = None,
    noise: float | None = None,
    seed: int | None = None,
    watch_deg: float | None = None,
    plan: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Closed loop (radial PID, gains in N m per m) beside the open loop on the
    same perturbed plant and noise, from all links at 0 deg at rest. ``None``
    keeps the default of ``hfm control`` (torque 0.05 N m, Kp 1.5, Ki 0.15,
    250 Hz, no error or noise). ``target`` (m) takes the reach solver's torque
    (raises ``Unreachable``). Returns ``closed``/``open`` (the CLI's figures:
    convergence angle, RMS after it, error at the watched angle, miss distance,
    passage, final torque, completed, ticks, end time), ``error_ratio_open_closed``,
    ``feed_forward_torque``, ``desired_torque``, ``watch_deg`` and the closed loop's
    ticks ``t``, ``r``, ``phi``, ``tau``, ``r_desired``. ``plan`` (a plan file of
    ``hfm plan -o``) with ``target``: the plan as the feed-forward, closed loop
    (the PID tracking its nominal path in time) beside open loop, as ``hfm
    control --plan``: ``passage_time``, ``nominal_miss_distance``,
    ``closed``/``open`` (``miss_distance``, ``point``, ``ticks``),
    ``miss_ratio_open_closed``, ``plant_masses``, ``plant_damping``, closed-loop
    ticks ``t``, ``r``, ``tau``."""
    ...

def montecarlo(
    chain: Chain,
    torque: float | None = None,
    target: tuple[float, float] | None = None,
    runs: int | None = None,
    seed: int | None = None,
    param_error: float | None = None,
    noise: float | None = None,
    closed: bool | None = None,
    desired_torque: float | None = None,
    kp: float | None = None,
    ki: float | None = None,
    kd: float | None = None,
    phi_step_deg: float | None = None,
    shard: tuple[int, int] | None = None,
    parts: list[dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Monte-Carlo spread of the TCP, closed loop by default (as ``hfm
    montecarlo``: 50 runs, 5 % parameter error, 2 % noise): ``phi_deg``,
    ``spread`` (m, NaN where a run never got there), ``max_spread``,
    ``mean_spread``, ``summary`` (the CLI's ``spread`` object),
    ``convergence_angle_deg`` and ``miss_distance`` (median, p10, p90, never,
    runs; None where not applicable), ``approach`` (with a target: the runs'
    nearest approaches and TCP at the nominal arrival, as the CLI's). A chain
    among pegs is allowed. Seeded and thread-independent.

    ``shard=(i, n)`` returns only the part of runs k with k % n == i (a plain
    dict, as an ``hfm montecarlo --shard`` part file); ``parts=[...]`` merges
    every shard's part into the whole study's dict, bit for bit (see
    ``hfm.distributed``)."""
    ...

def identify(
    chain: Chain,
    recordings: Sequence[str | os.PathLike[str] | tuple[Sequence[float], Sequence[float], Sequence[float]]],
    torques: Sequence[float] | None = None,
    per_joint: bool = False,
    fit_frame: bool = True,
    fit_onset: bool = True,
    expected_noise: float | None = None,
    max_iterations: int | None = None,
    fit_damping_rate: bool = False,
    fit_mass_scale: bool = False,
    marker: str | None = None,
    base_markers: tuple[str, str, str] | None = None,
    fix_frame: tuple[float, float, float] | None = None,
    fit_stiffness: bool = False,
    confidence: float | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    method: str = "auto",
    validate: Sequence[str | os.PathLike[str] | tuple[Sequence[float], Sequence[float], Sequence[float]]] | None = None,
    validate_torques: Sequence[float] | None = None,
    cross_validate: bool = False,
    select_links: Sequence[int] | None = None,
    delay: float | None = None,
    fit_delay: bool = False,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    loss: str = "squares",
    huber_threshold: float | None = None,
    profile: bool = False,
    split: str = "equal",
) -> dict[str, Any]:
    """The fit of ``hfm identify`` on recordings: CSV/C3D files read as the CLI
    reads them, or ``(t, x, y)`` sequences (s, m; NaN = missing), with their
    constant torques (N m; one for all or one per recording). ``None`` keeps the
    CLI's default (expected noise 0.5 mm, 50 iterations, marker ``TCP``).
    ``base_markers`` = (BASE1 on the motor axis, BASE2 on the +x axis, BASE3 on
    the +y side) gives the frame's start value; ``fix_frame`` = (deg, x m, y m)
    fixes it. ``fit_stiffness`` also fits the joint springs (a common scale on
    the chain's ``stiffness``, the CLI's ``--fit-stiffness``). Returns the
    figures of ``hfm identify --json``: ``estimates``
    (name, value, std_error, unit; frame rotation in deg), ``correlation``,
    ``fitted``, ``rms``, ``rms_per_recording``, ``rms_over_noise``,
    ``autocorrelation``, ``iterations``, ``converged``, ``failed``,
    ``warnings``, ``recordings``; and ``damping`` per joint. Each estimate
    has ``interval`` (level ``confidence``, default 0.95) and ``identified``;
    ``unidentified`` names what the data cannot fix. ``validate`` (held-out
    recordings, torques ``validate_torques``), ``cross_validate`` (leave one
    recording out) and ``select_links`` (fit N equal links for each N) add
    ``validation``, ``cross_validation`` and ``model_selection``, as the
    CLI's ``--validate``, ``--cross-validate`` and ``--select-links``. The
    measurement model: ``delay`` (s; given, or the start value with
    ``fit_delay``), ``bounds`` ({name: (lo, hi)} in the estimates' units,
    ``frame_rotation_deg`` in deg; each estimate's ``at_bound``), ``loss``
    ``"huber"`` (``huber_threshold`` in robust standard deviations; the
    result's ``robust`` lists the outliers) and ``profile`` (each damping
    estimate's ``profile`` interval); ``trace`` has the iterations.
    ``split="rope"``: ``select_links`` splits the chain as a rope (the CLI's
    ``--split rope``). ``torques=None``: rig records of ``hfm rig run --record``, each with its
    recorded commands (fit the ``delay`` with ``fit_delay=True``)."""
    ...

def plan(
    chain: Chain,
    target: tuple[float, float],
    torque_range: tuple[float, float] | None = None,
    first_grid: int | None = None,
    switch_step: float | None = None,
    max_switch: float | None = None,
    bracket_count: int | None = None,
    objective: str | None = None,
    segments: int | None = None,
    runs: int | None = None,
    closed: bool = False,
    seed: int | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    method: str = "auto",
    max_speed: float | None = None,
) -> dict[str, Any]:
    """Torque plans through ``target`` (m) from rest at 0 (``segments``: 2 by
    default, 1 is ``hfm reach``'s constant torque, 3 a slower search), as
    ``hfm plan`` finds them (the same core call and defaults): ``tau_1`` until
    a switching time on the 250 Hz grid (every ``switch_step`` s up to
    ``max_switch`` s), then ``tau_2``. Returns ``hfm plan --json``'s figures:
    ``target``, ``reachable``, ``segments`` (``start``, ``end`` s, ``torque``
    N m) of the earliest plan, ``passage_time`` (s), ``miss_distance`` (m,
    re-simulated with DOP853 at rtol 1e-12), ``plans`` (every plan found, each
    with its ``peak_torque`` and TCP ``speed`` at the target), or
    ``unreachable`` with the ``nearest`` passage. ``objective``: ``"time"``
    (default, the earliest passage), ``"peak"`` (the smallest peak torque) or
    ``"speed"`` (the lowest TCP speed at the target) chooses the plan.
    ``runs``: a Monte Carlo of the chosen plan under the paper's 5 % parameter
    error and 2 % noise (``monte_carlo``: each run's nearest approach, their
    distribution and the passage points' spread, m), open loop or ``closed``
    (the radial PID tracking the nominal path in time)."""
    ...

def plan_coverage(
    chain: Chain,
    segments: int = 2,
    start_sets_deg: list[list[float]] | None = None,
    torque_range: tuple[float, float] | None = None,
    grid: int | None = None,
    tolerance_cells: float | None = None,
    max_torques: int | None = None,
    first_grid: int | None = None,
    switch_step: float | None = None,
    max_switch: float | None = None,
    max_last: float | None = None,
    last_floor: float | None = None,
    robust: bool = False,
    rtol: float | None = None,
    atol: float | None = None,
    method: str = "auto",
) -> dict[str, Any]:
    """What K-segment torque plans cover, as ``hfm workspace --segments K
    --json`` maps it (the same core call and defaults): ``sets`` (each set's
    ``coverage`` by the plans, ``robust_coverage`` by the strips between close
    paths alone (``robust=True`` refines for it), ``single`` by constant
    torques, 0..1, and
    the nearest covered cells to the axis, m), ``shape``, ``switch_states``,
    ``paths``, ``truncated_paths``, ``converged``, ``symmetry`` and the last
    set's ``raster`` (grid x grid booleans, row j = y from the bottom)."""
    ...

def paper(
    chain: Chain | None = None,
    runs: int | None = None,
    seeds: int | None = None,
    grid: int | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    method: str = "auto",
) -> dict[str, Any]:
    """The reproduction of the paper (the computation of ``hfm paper``, without
    drawing): ``claims`` (claim, paper, hfm), ``parameters``, ``warnings``,
    ``window_deg``, ``coverage``, ``coverage_per_start``, ``coverage_two_starts``,
    ``fitted_damping``, ``targets``. ``None`` keeps the CLI's default (50 runs,
    20 seeds, grid 400; a few seconds to a minute)."""
    ...

def verify(
    chain: Chain,
    target: tuple[float, float],
    torque: float,
    start_deg: float = 0.0,
    method: str = "dop853",
    max_duration: float | None = None,
) -> dict[str, Any]:
    """The independent check of ``hfm reach --verify``: the first cycle of
    ``torque`` traced again at rtol = atol = 1e-12, samples 2e-6 m apart;
    ``miss`` (m), ``closest_t`` (s), ``closest`` (m), ``ok`` (miss <= 1e-4 m),
    and the method, tolerances and spacing used."""
    ...

def load_scenario(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A scenario file (TOML, as ``--scenario``) over the defaults: ``chain``
    (a :class:`Chain`), ``theta0``, ``omega0`` (per link), ``torque``,
    ``method``, ``rtol``, ``atol``."""
    ...

def export(
    chain: Chain,
    format: str = "mjcf",
    torque: float | None = None,
    theta0: Optional[FloatOrList] = None,
    omega0: Optional[FloatOrList] = None,
) -> str:
    """The chain as a MuJoCo (``"mjcf"``) or URDF (``"urdf"``) model: the text
    ``hfm export`` writes (start and torque in the MJCF's keyframe and
    actuator; torque default the CLI's 0.05 N m)."""

def read_recording(
    path: str | os.PathLike[str],
    marker: str = "TCP",
    units: str = "m",
    time_column: str | None = None,
    x_column: str | None = None,
    y_column: str | None = None,
    torque_column: str | None = None,
    rate: float | None = None,
) -> dict[str, Any]:
    """A motion-capture recording (CSV or C3D) as ``hfm identify`` reads it:
    ``t``, ``x``, ``y`` (NaN where missing) of ``marker``, ``labels``, ``rate``,
    ``torque`` (the ``torque_column``, or None)."""
    ...

def converge(
    splits: Sequence[int] | None = None,
    length: float | None = None,
    mass: float | None = None,
    bending_damping: float | None = None,
    base_damping: float | None = None,
    torque: float | None = None,
    duration: float | None = None,
    sample_interval: float | None = None,
    tol: float | None = None,
    fit_three_links: bool = False,
    recording_links: int | None = None,
    noise: float | None = None,
    seed: int = 0,
    per_joint: bool = False,
) -> dict[str, Any]:
    """The rope limit of ``hfm converge``: ``rows`` (per split: links,
    max_distance, path_distance, end_distance, inner_damping, steps) and
    ``three_link_fit`` (as the CLI's JSON, or None)."""
    ...


def design(
    grid: dict[str, Any] | None = None,
    shard: tuple[int, int] | None = None,
    parts: list[dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """A design study, as ``hfm design``: ``grid`` holds the keys ``links``,
    ``total_length`` (m), ``total_mass`` (kg), ``profile`` ('uniform',
    'tapered', 'tip-heavy'), ``damping`` (N m s/rad), ``torque_limit`` (N m),
    each a list, and ``coverage_grid``, ``max_torques``, ``runs``, ``seed``,
    ``target``; a key left out keeps its default. Returns ``rows`` (one dict
    per design, the CLI's CSV columns), ``pareto`` and ``front``.
    ``shard=(i, n)`` returns a part, ``parts=[...]`` merges them (see
    ``hfm.distributed.design``)."""
