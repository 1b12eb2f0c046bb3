//! Butcher tableaus of the stiffly accurate, L-stable diagonally implicit
//! Runge-Kutta methods that [`super::Dirk`] runs: Hairer-Wanner's SDIRK4
//! and Kennedy-Carpenter's ESDIRK5(4)7L\[2\]SA2.

/// Most stages of a tableau.
pub const MAX_STAGES: usize = 7;

/// A stiffly accurate DIRK tableau (`b` = the last row of `a`) with an
/// embedded estimate; an explicit first stage (`c_1 = 0`, `a_11 = 0`: the
/// derivative at the step's start, which the last stage of the previous step
/// gives) when `explicit_first`.
#[derive(Debug, Clone, Copy)]
pub struct Tableau {
    /// The method's name as the CLI spells it.
    pub name: &'static str,
    /// Number of stages.
    pub stages: usize,
    /// The diagonal coefficient of the implicit stages.
    pub gamma: f64,
    /// Stage times, in units of the step.
    pub c: [f64; MAX_STAGES],
    /// The coefficients, row `i` for stage `i` (below the diagonal).
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// `b - bhat`: the weights of the error estimate.
    pub e: [f64; MAX_STAGES],
    /// Whether the first stage is explicit (ESDIRK).
    pub explicit_first: bool,
    /// Order of the embedded solution: the estimate is `O(h^(p + 1))`.
    pub embedded_order: u32,
    /// Whether the estimate needs the filter `(I - h gamma J)^{-1}`: when
    /// the embedded method is not L-stable (its estimate of a stiff, decayed
    /// component would not decay), as SDIRK4's (`bhat_5 = 0`). Kennedy and
    /// Carpenter's embedded methods are L-stable themselves.
    pub filter: bool,
    /// The factor on `h sum_j e_j K_j` that makes the estimate bound the
    /// local error of the propagated (higher-order) solution.
    pub estimate_factor: f64,
    /// Whether a stage solve may stop on the error left after its last
    /// fixed-point update (`rho / (1 - rho)` times its size) instead of on
    /// the update's size: where the coefficients are moderate (ESDIRK5's are
    /// below 1.5 in modulus). SDIRK4's large ones (`125/16`, `85/12`) amplify
    /// what its stages leave: stopping on the error left made its rope N = 30
    /// at rtol 1e-6 err 3.5x more.
    pub stop_on_error_left: bool,
}

impl Tableau {
    /// The first stage that is solved (the others are known).
    pub fn first_implicit(&self) -> usize {
        usize::from(self.explicit_first)
    }

    /// SDIRK4: 5 stages, order 4 with an order-3 estimate, `gamma = 1/4`
    /// (Hairer-Wanner, *Solving ODEs II*, 2nd ed. 1996, Table IV.6.5):
    ///
    /// ```text
    ///  1/4   | 1/4
    ///  3/4   | 1/2        1/4
    ///  11/20 | 17/50      -1/25      1/4
    ///  1/2   | 371/1360   -137/2720  15/544   1/4
    ///  1     | 25/24      -49/48     125/16   -85/12  1/4
    ///  ------+-------------------------------------------
    ///  b     | 25/24      -49/48     125/16   -85/12  1/4
    ///  bhat  | 59/48      -17/96     225/32   -85/12  0
    /// ```
    pub fn sdirk4() -> Self {
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let rows: [[f64; 5]; 5] = [
            [0.25, 0.0, 0.0, 0.0, 0.0],
            [0.5, 0.25, 0.0, 0.0, 0.0],
            [17.0 / 50.0, -1.0 / 25.0, 0.25, 0.0, 0.0],
            [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.25, 0.0],
            [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.25],
        ];
        for (i, row) in rows.iter().enumerate() {
            a[i][..5].copy_from_slice(row);
        }
        let bhat = [59.0 / 48.0, -17.0 / 96.0, 225.0 / 32.0, -85.0 / 12.0, 0.0];
        Self::with(
            "sdirk4",
            0.25,
            [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0],
            a,
            bhat,
            false,
            3,
            true,
        )
    }

    /// ESDIRK5(4)7L\[2\]SA2: 7 stages (the first explicit), order 5 with an
    /// order-4 estimate, stage order 2, `gamma = 23/125`, every stage time in
    /// `[0, 1]` (Kennedy and Carpenter, *Diagonally implicit Runge-Kutta
    /// methods for stiff ODEs*, Appl. Numer. Math. 146, 2019, and NASA/TM-2016-
    /// 219173, Sec. 7.2; the rational approximations of the published table).
    /// The first column and the first weight follow from the row sums
    /// (`a_i1 = c_i - sum_j>1 a_ij`, `b_1 = 1 - sum_j>1 b_j`).
    pub fn esdirk5() -> Self {
        const G: f64 = 23.0 / 125.0;
        let c = [
            0.0,
            46.0 / 125.0,
            7121331996143.0 / 11335814405378.0,
            49.0 / 353.0,
            3706679970760.0 / 5295570149437.0,
            347.0 / 382.0,
            1.0,
        ];
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        a[1][1] = G;
        a[2][1] = 791020047304.0 / 3561426431547.0;
        a[2][2] = G;
        a[3][1] = -158159076358.0 / 11257294102345.0;
        a[3][2] = -85517644447.0 / 5003708988389.0;
        a[3][3] = G;
        a[4][1] = -1653327111580.0 / 4048416487981.0;
        a[4][2] = 1514767744496.0 / 9099671765375.0;
        a[4][3] = 14283835447591.0 / 12247432691556.0;
        a[4][4] = G;
        a[5][1] = -4540011970825.0 / 8418487046959.0;
        a[5][2] = -1790937573418.0 / 7393406387169.0;
        a[5][3] = 10819093665085.0 / 7266595846747.0;
        a[5][4] = 4109463131231.0 / 7386972500302.0;
        a[5][5] = G;
        let mut b = [
            0.0,
            -188593204321.0 / 4778616380481.0,
            2809310203510.0 / 10304234040467.0,
            1021729336898.0 / 2364210264653.0,
            870612361811.0 / 2470410392208.0,
            -1307970675534.0 / 8059683598661.0,
            G,
        ];
        b[0] = 1.0 - b[1..].iter().sum::<f64>();
        let mut bhat = [
            0.0,
            -582099335757.0 / 7214068459310.0,
            615023338567.0 / 3362626566945.0,
            3192122436311.0 / 6174152374399.0,
            6156034052041.0 / 14430468657929.0,
            -1011318518279.0 / 9693750372484.0,
            1914490192573.0 / 13754262428401.0,
        ];
        bhat[0] = 1.0 - bhat[1..].iter().sum::<f64>();
        a[6] = b;
        for i in 1..6 {
            a[i][0] = c[i] - a[i][1..].iter().sum::<f64>();
        }
        Self {
            // The embedded weights miss the order-5 conditions by only ~1e-3,
            // so `b - bhat` is small: at loose tolerances, where the h^6 terms
            // of the order-5 solution's error are not yet small against it, the
            // raw difference fell short of the actual local error by up to 5.1x
            // (the spinning rig at rtol 1e-4; 2.0x on a rope, 1.0x at 1e-8;
            // tests/implicit.rs). Scaled by 6 it bounds it there, at the price
            // of steps 6^(1/5) = 1.43x shorter than the raw estimate would allow.
            estimate_factor: 6.0,
            stop_on_error_left: true,
            ..Self::with("esdirk5", G, c, a, bhat, true, 4, false)
        }
    }

    /// The tableau of `S` stages from its parts (`bhat`: the embedded
    /// weights; `b` is the last row of `a`).
    #[allow(clippy::too_many_arguments)]
    fn with<const S: usize>(
        name: &'static str,
        gamma: f64,
        c: [f64; S],
        a: [[f64; MAX_STAGES]; MAX_STAGES],
        bhat: [f64; S],
        explicit_first: bool,
        embedded_order: u32,
        filter: bool,
    ) -> Self {
        let mut cc = [0.0; MAX_STAGES];
        cc[..S].copy_from_slice(&c);
        let mut e = [0.0; MAX_STAGES];
        for j in 0..S {
            e[j] = a[S - 1][j] - bhat[j];
        }
        Self {
            name,
            stages: S,
            gamma,
            c: cc,
            a,
            e,
            explicit_first,
            embedded_order,
            filter,
            estimate_factor: 1.0,
            stop_on_error_left: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions up to each method's order (bushy and tall trees
    /// up to order 5: `sum b c^k = 1/(k+1)`, `sum b a c = 1/6`, ...), the
    /// stage times as the row sums, the diagonal, and the embedded weights'
    /// order: checks of the typed-in coefficients against the theory, not
    /// against themselves.
    #[test]
    fn the_tableaus_satisfy_their_order_conditions() {
        for (t, p) in [(Tableau::sdirk4(), 4), (Tableau::esdirk5(), 5)] {
            let s = t.stages;
            let b = t.a[s - 1];
            let bhat: Vec<f64> = (0..s).map(|j| b[j] - t.e[j]).collect();
            for i in 0..s {
                let row: f64 = t.a[i][..s].iter().sum();
                assert!((row - t.c[i]).abs() < 1e-12, "row {i}: {row} vs {}", t.c[i]);
                let diag = if i == 0 && t.explicit_first {
                    0.0
                } else {
                    t.gamma
                };
                assert_eq!(t.a[i][i], diag);
            }
            let ac = |k: u32| -> Vec<f64> {
                (0..s)
                    .map(|i| (0..s).map(|j| t.a[i][j] * t.c[j].powi(k as i32)).sum())
                    .collect()
            };
            let check = |w: &[f64], order: u32, tol: f64| {
                for k in 0..order {
                    let v: f64 = (0..s).map(|j| w[j] * t.c[j].powi(k as i32)).sum();
                    assert!((v - 1.0 / f64::from(k + 1)).abs() < tol, "c^{k}: {v}");
                }
                if order >= 3 {
                    let v: f64 = (0..s).map(|i| w[i] * ac(1)[i]).sum();
                    assert!((v - 1.0 / 6.0).abs() < tol, "b a c: {v}");
                }
                if order >= 4 {
                    let v: f64 = (0..s).map(|i| w[i] * ac(2)[i]).sum();
                    assert!((v - 1.0 / 12.0).abs() < tol, "b a c^2: {v}");
                    let v: f64 = (0..s).map(|i| w[i] * t.c[i] * ac(1)[i]).sum();
                    assert!((v - 1.0 / 8.0).abs() < tol, "b c a c: {v}");
                    let aac: Vec<f64> = (0..s)
                        .map(|i| (0..s).map(|j| t.a[i][j] * ac(1)[j]).sum())
                        .collect();
                    let v: f64 = (0..s).map(|i| w[i] * aac[i]).sum();
                    assert!((v - 1.0 / 24.0).abs() < tol, "b a a c: {v}");
                }
                if order >= 5 {
                    let v: f64 = (0..s).map(|i| w[i] * ac(3)[i]).sum();
                    assert!((v - 1.0 / 20.0).abs() < tol, "b a c^3: {v}");
                    let v: f64 = (0..s).map(|i| w[i] * t.c[i].powi(2) * ac(1)[i]).sum();
                    assert!((v - 1.0 / 10.0).abs() < tol, "b c^2 a c: {v}");
                    let v: f64 = (0..s).map(|i| w[i] * ac(1)[i].powi(2)).sum();
                    assert!((v - 1.0 / 20.0).abs() < tol, "b (a c)^2: {v}");
                }
            };
            // The rational approximations of the published coefficients hold
            // the conditions to about 1e-12.
            check(&b, p, 1e-10);
            check(&bhat, p - 1, 1e-10);
            // The estimate is of order p - 1 only: some order-p condition fails.
            let v: f64 = (0..s).map(|j| bhat[j] * t.c[j].powi(p as i32 - 1)).sum();
            let w: f64 = (0..s).map(|i| bhat[i] * ac(p - 2)[i]).sum();
            assert!(
                (v - 1.0 / f64::from(p)).abs() > 1e-6
                    || (w - 1.0 / ((p as f64) * (p as f64 - 1.0))).abs() > 1e-6,
                "the embedded weights are of order {p} too"
            );
        }
    }
}
