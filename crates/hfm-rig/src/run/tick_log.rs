//! The tick log's format: its columns ([`LOG_HEADER`]) and the cells of
//! optional numbers (empty for `None`).

/// Columns of the tick log: `t` the tick's deadline on the grid `k / rate`
/// (s from the first tick), `t_wall` when it ran (s, same origin), `x`, `y`,
/// `r`, `phi` the measured TCP in the model frame (m; `phi` the polar angle
/// swept since the first frame, rad), `r_desired` and `error` the
/// controller's (m, empty where it has none), `tau_cmd` the torque in force
/// after the tick (N m, to 0.1 µN m: the protocol carries µN m), `acked` 1 if the board acknowledged it within the
/// tick, `late_us` the tick's lateness (µs), `skipped` 0 for a tick served,
/// else the number of consecutive deadlines no tick served, from `t` on one
/// period apart (measurement columns empty, `tau_cmd` the held torque).
pub const LOG_HEADER: &str = "t,t_wall,x,y,r,phi,r_desired,error,tau_cmd,acked,late_us,skipped";

/// Writes an optional number, empty for `None`.
pub(super) struct Cell(pub(super) Option<f64>);

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(v) => write!(f, "{v:.6}"),
            None => Ok(()),
        }
    }
}
