"""hfm: simulation of single-actuator hyper-flexible manipulators.

Python bindings of the Rust core ``hfm-core``. SI units throughout (m, kg,
N m, N m s/rad, rad, s); start angles of the analysis functions in degrees.
Bad input raises ``ValueError`` with the library's message, a failed
integration or a diverged fit ``RuntimeError`` (the core's one classification,
``hfm_core::Error::is_input``, as the CLI's exit codes 2 and 1), an unreachable
target :class:`Unreachable`.
"""

from ._hfm import (
    Chain,
    Unreachable,
    control,
    converge,
    coverage,
    design,
    export,
    first_cycle,
    identify,
    load_scenario,
    montecarlo,
    paper,
    pivot,
    plan,
    plan_coverage,
    reach,
    reach_batch,
    read_recording,
    simulate,
    sweep,
    verify,
)

__all__ = [
    "Chain",
    "Unreachable",
    "simulate",
    "export",
    "first_cycle",
    "sweep",
    "coverage",
    "design",
    "reach",
    "reach_batch",
    "control",
    "montecarlo",
    "pivot",
    "plan",
    "plan_coverage",
    "identify",
    "paper",
    "verify",
    "load_scenario",
    "read_recording",
    "converge",
]
__version__ = "0.1.0"
