//! Start values of the fit: each onset shortly before the marker first
//! moves, and the mocap frame (a given guess, or the best rotation on a
//! 10 deg grid with the offset solved in closed form).

use super::model::{rotate, ModelSamples};
use super::Observation;

/// A first guess of the onset: shortly before the TCP first moves 1 mm (or
/// three times the expected noise) from where it rests.
pub(super) fn onset_guess(obs: &Observation, noise: f64) -> f64 {
    let valid: Vec<(f64, [f64; 2])> = obs
        .t
        .iter()
        .zip(&obs.xy)
        .filter(|(_, p)| !p[0].is_nan() && !p[1].is_nan())
        .map(|(t, p)| (*t, *p))
        .collect();
    let Some(&(t_first, _)) = valid.first() else {
        return obs.t.first().copied().unwrap_or(0.0);
    };
    let k = valid.len().min(10);
    let rest = [
        valid[..k].iter().map(|v| v.1[0]).sum::<f64>() / k as f64,
        valid[..k].iter().map(|v| v.1[1]).sum::<f64>() / k as f64,
    ];
    let limit = (3.0 * noise).max(1e-3);
    valid
        .iter()
        .find(|(_, p)| (p[0] - rest[0]).hypot(p[1] - rest[1]) > limit)
        .map_or(t_first, |(t, _)| (t - 0.005).max(t_first))
}

/// The best rotation (rad) on a 10 deg grid with its least-squares offset
/// (m), for the model positions `models` of the recordings: the offset of a
/// fixed rotation is the mean of measured minus rotated model positions.
pub(super) fn frame_on_grid(recs: &[Observation], models: &[ModelSamples]) -> (f64, f64, f64) {
    let pairs = || {
        recs.iter().zip(models).flat_map(|(obs, (pos, _))| {
            (obs.xy.iter().zip(pos)).filter(|(m, _)| !m[0].is_nan() && !m[1].is_nan())
        })
    };
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    for step in 0..36 {
        let psi = (step as f64 * 10.0 - 180.0).to_radians();
        let (mut sx, mut sy, mut cnt) = (0.0, 0.0, 0.0);
        for (m, pm) in pairs() {
            let q = rotate(psi, *pm);
            sx += m[0] - q[0];
            sy += m[1] - q[1];
            cnt += 1.0;
        }
        let (ox, oy) = (sx / cnt, sy / cnt);
        let ss: f64 = pairs()
            .map(|(m, pm)| {
                let q = rotate(psi, *pm);
                (m[0] - q[0] - ox).powi(2) + (m[1] - q[1] - oy).powi(2)
            })
            .sum();
        if ss < best.0 {
            best = (ss, psi, ox, oy);
        }
    }
    (best.1, best.2, best.3)
}
