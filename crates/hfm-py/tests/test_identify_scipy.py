"""hfm's fit, its covariance and its Student-t intervals against scipy: the
same synthetic problem (two recordings of the paper's rig at 0.03 and 0.07
N m, 0.5 mm noise, the damping and a mass scale fitted, frame and onsets
fixed) fitted by scipy.optimize.least_squares on residuals from
hfm.simulate, the covariance s^2 (J^T J)^-1 from scipy's central-difference
Jacobian and the intervals from scipy.stats.t."""

import numpy as np
import pytest

import hfm

scipy_opt = pytest.importorskip("scipy.optimize")
stats = pytest.importorskip("scipy.stats")

TORQUES = (0.03, 0.07)
MASS = 0.013


# Both sides simulate at rtol = atol = 1e-11: the Jacobians' finite
# differences then see no integrator noise.
TOL = 1e-11


def paths(b, scale):
    chain = hfm.Chain(links=3, damping=[b], mass=[MASS * scale] * 3)
    return [hfm.simulate(chain, torque=tau, duration=0.5, sample_interval=0.001, rtol=TOL, atol=TOL)
            for tau in TORQUES]


def test_the_fit_and_its_intervals_match_scipy():
    rng = np.random.default_rng(3)
    recordings = []
    for s in paths(1.5e-4, 1.0):
        x = np.asarray(s["x"]) + 5e-4 * rng.standard_normal(len(s["x"]))
        y = np.asarray(s["y"]) + 5e-4 * rng.standard_normal(len(s["y"]))
        recordings.append((np.asarray(s["t"]), x, y))
    guess = hfm.Chain(links=3, damping=[2.1e-4])
    fit = hfm.identify(guess, recordings, list(TORQUES), fit_frame=False, fit_onset=False,
                       fit_mass_scale=True, confidence=0.9, rtol=TOL, atol=TOL)
    est = {e["name"]: e for e in fit["estimates"]}

    def residuals(p):
        out = []
        for (t, x, y), s in zip(recordings, paths(np.exp(p[0]), np.exp(p[1]))):
            out += [x - np.asarray(s["x"]), y - np.asarray(s["y"])]
        return np.concatenate(out)

    r = scipy_opt.least_squares(residuals, [np.log(2.1e-4), 0.0], xtol=1e-15, ftol=1e-15,
                                gtol=1e-15, jac="3-point", diff_step=1e-5, method="trf")
    m, p = r.jac.shape
    s2 = (r.fun ** 2).sum() / (m - p)
    cov = s2 * np.linalg.inv(r.jac.T @ r.jac)
    values = np.exp(r.x)
    tq = stats.t.ppf(0.95, m - p)
    for k, name in enumerate(["damping", "mass_scale"]):
        e = est[name]
        assert e["identified"]
        assert e["value"] == pytest.approx(values[k], rel=1e-6)
        # The standard error in the logarithm: the covariance's diagonal.
        assert (e["std_error"] / e["value"]) ** 2 == pytest.approx(cov[k, k], rel=1e-6)
        lo, hi = values[k] * np.exp(-tq * np.sqrt(cov[k, k])), values[k] * np.exp(tq * np.sqrt(cov[k, k]))
        assert e["interval"] == pytest.approx([lo, hi], rel=1e-6)
    # The correlation of the two.
    c = fit["correlation"]
    i, j = c["names"].index("damping"), c["names"].index("mass_scale")
    assert c["matrix"][i][j] == pytest.approx(cov[0, 1] / np.sqrt(cov[0, 0] * cov[1, 1]), rel=1e-6)
    assert fit["confidence"] == 0.9 and fit["unidentified"] == []
