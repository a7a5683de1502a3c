//! An adaptive explicit Runge–Kutta integrator: the Dormand–Prince 8(5,3) pair of Hairer, Nørsett
//! and Wanner (*Solving ODEs I*, 2nd ed., §II.10, code DOP853).
//!
//! Why DOP853: the simulator must hold errors near round-off (rtol ≈ 1e-12) over 30 s on a
//! smooth, non-stiff system whose right-hand side is only C⁰ at the plan's sample times (the
//! torques are linear between samples). An 8th-order method takes one or two steps per sample
//! interval at that tolerance, which is far cheaper than any low-order pair, and the 5th/3rd-order
//! combined error estimate of DOP853 is robust at tight tolerances. The integrator never steps
//! across a breakpoint: [`Dop853::integrate`] integrates one smooth piece `[t0, t1]` and clips its
//! last step to land on `t1` exactly, so sample times are hit without interpolation.
//!
//! The 12 stages (13 with FSAL, not used here) and the coefficients are those of DOP853.

#![allow(clippy::excessive_precision)] // the published coefficients, digit for digit

use crate::error::{Error, Result};

// Nodes c_i.
const C2: f64 = 0.526001519587677318785587544488e-01;
const C3: f64 = 0.789002279381515978178381316732e-01;
const C4: f64 = 0.118350341907227396726757197510e+00;
const C5: f64 = 0.281649658092772603273242802490e+00;
const C6: f64 = 0.333333333333333333333333333333e+00;
const C7: f64 = 0.25e+00;
const C8: f64 = 0.307692307692307692307692307692e+00;
const C9: f64 = 0.651282051282051282051282051282e+00;
const C10: f64 = 0.6e+00;
const C11: f64 = 0.857142857142857142857142857142e+00;

// 8th-order weights b_i.
const B1: f64 = 5.42937341165687622380535766363e-2;
const B6: f64 = 4.45031289275240888144113950566e0;
const B7: f64 = 1.89151789931450038304281599044e0;
const B8: f64 = -5.8012039600105847814672114227e0;
const B9: f64 = 3.1116436695781989440891606237e-1;
const B10: f64 = -1.52160949662516078556178806805e-1;
const B11: f64 = 2.01365400804030348374776537501e-1;
const B12: f64 = 4.47106157277725905176885569043e-2;

// 3rd-order error weights (b − bhh).
const BHH1: f64 = 0.244094488188976377952755905512e+00;
const BHH2: f64 = 0.733846688281611857341361741547e+00;
const BHH3: f64 = 0.220588235294117647058823529412e-01;

// 5th-order error weights.
const ER1: f64 = 0.1312004499419488073250102996e-01;
const ER6: f64 = -0.1225156446376204440720569753e+01;
const ER7: f64 = -0.4957589496572501915214079952e+00;
const ER8: f64 = 0.1664377182454986536961530415e+01;
const ER9: f64 = -0.3503288487499736816886487290e+00;
const ER10: f64 = 0.3341791187130174790297318841e+00;
const ER11: f64 = 0.8192320648511571246570742613e-01;
const ER12: f64 = -0.2235530786388629525884427845e-01;

// Stage matrix a_ij (non-zero entries only).
const A21: f64 = 5.26001519587677318785587544488e-2;
const A31: f64 = 1.97250569845378994544595329183e-2;
const A32: f64 = 5.91751709536136983633785987549e-2;
const A41: f64 = 2.95875854768068491816892993775e-2;
const A43: f64 = 8.87627564304205475450678981324e-2;
const A51: f64 = 2.41365134159266685502369798665e-1;
const A53: f64 = -8.84549479328286085344864962717e-1;
const A54: f64 = 9.24834003261792003115737966543e-1;
const A61: f64 = 3.7037037037037037037037037037e-2;
const A64: f64 = 1.70828608729473871279604482173e-1;
const A65: f64 = 1.25467687566822425016691814123e-1;
const A71: f64 = 3.7109375e-2;
const A74: f64 = 1.70252211019544039314978060272e-1;
const A75: f64 = 6.02165389804559606850219397283e-2;
const A76: f64 = -1.7578125e-2;
const A81: f64 = 3.70920001185047927108779319836e-2;
const A84: f64 = 1.70383925712239993810214054705e-1;
const A85: f64 = 1.07262030446373284651809199168e-1;
const A86: f64 = -1.53194377486244017527936158236e-2;
const A87: f64 = 8.27378916381402288758473766002e-3;
const A91: f64 = 6.24110958716075717114429577812e-1;
const A94: f64 = -3.36089262944694129406857109825e0;
const A95: f64 = -8.68219346841726006818189891453e-1;
const A96: f64 = 2.75920996994467083049415600797e1;
const A97: f64 = 2.01540675504778934086186788979e1;
const A98: f64 = -4.34898841810699588477366255144e1;
const A101: f64 = 4.77662536438264365890433908527e-1;
const A104: f64 = -2.48811461997166764192642586468e0;
const A105: f64 = -5.90290826836842996371446475743e-1;
const A106: f64 = 2.12300514481811942347288949897e1;
const A107: f64 = 1.52792336328824235832596922938e1;
const A108: f64 = -3.32882109689848629194453265587e1;
const A109: f64 = -2.03312017085086261358222928593e-2;
const A111: f64 = -9.3714243008598732571704021658e-1;
const A114: f64 = 5.18637242884406370830023853209e0;
const A115: f64 = 1.09143734899672957818500254654e0;
const A116: f64 = -8.14978701074692612513997267357e0;
const A117: f64 = -1.85200656599969598641566180701e1;
const A118: f64 = 2.27394870993505042818970056734e1;
const A119: f64 = 2.49360555267965238987089396762e0;
const A1110: f64 = -3.0467644718982195003823669022e0;
const A121: f64 = 2.27331014751653820792359768449e0;
const A124: f64 = -1.05344954667372501984066689879e1;
const A125: f64 = -2.00087205822486249909675718444e0;
const A126: f64 = -1.79589318631187989172765950534e1;
const A127: f64 = 2.79488845294199600508499808837e1;
const A128: f64 = -2.85899827713502369474065508674e0;
const A129: f64 = -8.87285693353062954433549289258e0;
const A1210: f64 = 1.23605671757943030647266201528e1;
const A1211: f64 = 6.43392746015763530355970484046e-1;

/// The DOP853 Butcher tableau as dense arrays (row i = stage i+1), for tests of the order
/// conditions: `(c, a, b)` with 12 stages.
pub fn tableau() -> ([f64; 12], [[f64; 12]; 12], [f64; 12]) {
    let c = [0.0, C2, C3, C4, C5, C6, C7, C8, C9, C10, C11, 1.0];
    let mut a = [[0.0; 12]; 12];
    a[1][0] = A21;
    a[2][..2].copy_from_slice(&[A31, A32]);
    a[3][..3].copy_from_slice(&[A41, 0.0, A43]);
    a[4][..4].copy_from_slice(&[A51, 0.0, A53, A54]);
    a[5][..5].copy_from_slice(&[A61, 0.0, 0.0, A64, A65]);
    a[6][..6].copy_from_slice(&[A71, 0.0, 0.0, A74, A75, A76]);
    a[7][..7].copy_from_slice(&[A81, 0.0, 0.0, A84, A85, A86, A87]);
    a[8][..8].copy_from_slice(&[A91, 0.0, 0.0, A94, A95, A96, A97, A98]);
    a[9][..9].copy_from_slice(&[A101, 0.0, 0.0, A104, A105, A106, A107, A108, A109]);
    a[10][..10].copy_from_slice(&[A111, 0.0, 0.0, A114, A115, A116, A117, A118, A119, A1110]);
    a[11][..11]
        .copy_from_slice(&[A121, 0.0, 0.0, A124, A125, A126, A127, A128, A129, A1210, A1211]);
    let b = [B1, 0.0, 0.0, 0.0, 0.0, B6, B7, B8, B9, B10, B11, B12];
    (c, a, b)
}

/// Error-control settings of [`Dop853`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dop853Settings {
    /// relative tolerance per component (default 1e-12)
    pub rtol: f64,
    /// absolute tolerance per component (default 1e-14)
    pub atol: f64,
    /// largest step (s); default ∞ (pieces are bounded by the sample spacing anyway)
    pub h_max: f64,
    /// step limit over the whole integration, accepted and rejected (default 10 000 000)
    pub max_steps: usize,
}

impl Default for Dop853Settings {
    fn default() -> Self {
        Dop853Settings { rtol: 1e-12, atol: 1e-14, h_max: f64::INFINITY, max_steps: 10_000_000 }
    }
}

/// Work counters of an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    pub accepted: usize,
    pub rejected: usize,
    /// right-hand-side evaluations
    pub evaluations: usize,
}

/// The DOP853 stepper with its scratch space and step-size memory.
#[derive(Debug, Clone)]
pub struct Dop853 {
    pub settings: Dop853Settings,
    pub stats: Stats,
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    /// proposed next step (carried across pieces); None before the first step
    h_next: Option<f64>,
}

fn failed(message: String) -> Error {
    Error::Failed { status: "numerical_error".into(), message }
}

impl Dop853 {
    /// A stepper for systems of dimension `n`.
    pub fn new(n: usize, settings: Dop853Settings) -> Dop853 {
        Dop853 {
            settings,
            stats: Stats::default(),
            k: vec![vec![0.0; n]; 12],
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            h_next: None,
        }
    }

    /// Advances `y` from `t0` to `t1` (> t0) on a piece where `f(t, y, dy)` is smooth, with
    /// adaptive steps; the last step is clipped to land on `t1`. `f` may fail (its error is
    /// returned); non-finite values, step-size underflow and the step limit fail with
    /// `numerical_error`.
    pub fn integrate<F>(&mut self, f: &mut F, t0: f64, t1: f64, y: &mut [f64]) -> Result<()>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<()>,
    {
        let n = y.len();
        let span = t1 - t0;
        if !(span > 0.0 && span.is_finite()) {
            return Err(failed(format!("integrator: empty or invalid interval [{t0}, {t1}]")));
        }
        let s = self.settings;
        let mut t = t0;
        let mut h = self.h_next.unwrap_or(span).min(s.h_max);
        let mut last_rejected = false;
        while t < t1 {
            if self.stats.accepted + self.stats.rejected >= s.max_steps {
                return Err(failed(format!(
                    "integrator: more than {} steps before t = {t1}",
                    s.max_steps
                )));
            }
            let remaining = t1 - t;
            let hs = if h >= remaining * (1.0 - 1e-12) { remaining } else { h };
            if hs <= 8.0 * f64::EPSILON * t.abs().max(span) {
                return Err(failed(format!("integrator: step size underflow at t = {t}")));
            }
            let err = self.step(f, t, hs, y, n)?;
            let factor = if err == 0.0 { 6.0 } else { (0.9 * err.powf(-0.125)).clamp(0.333, 6.0) };
            if err <= 1.0 {
                self.stats.accepted += 1;
                y.copy_from_slice(&self.ynew[..n]);
                t = if hs == remaining { t1 } else { t + hs };
                let grow = if last_rejected { factor.min(1.0) } else { factor };
                // A step clipped to land on t1 says little about the next one: keep the
                // unclipped proposal unless the error allows more.
                let proposal = hs * grow;
                h = if hs < h { h.max(proposal) } else { proposal }.min(s.h_max);
                last_rejected = false;
            } else {
                self.stats.rejected += 1;
                h = hs * factor.min(1.0);
                last_rejected = true;
            }
        }
        self.h_next = Some(h);
        Ok(())
    }

    /// One trial step of size h from (t, y); writes the 8th-order solution to `ynew` and returns
    /// the scaled error norm (≤ 1 means accept).
    fn step<F>(&mut self, f: &mut F, t: f64, h: f64, y: &[f64], n: usize) -> Result<f64>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<()>,
    {
        let k = &mut self.k;
        let yt = &mut self.ytmp;
        macro_rules! stage {
            ($dst:expr, $c:expr, [$(($a:expr, $src:expr)),*]) => {{
                for i in 0..n {
                    yt[i] = y[i] + h * (0.0 $(+ $a * k[$src][i])*);
                }
                let (_, rest) = k.split_at_mut($dst);
                f(t + $c * h, &yt[..], &mut rest[0])?;
            }};
        }
        f(t, y, &mut k[0])?;
        stage!(1, C2, [(A21, 0)]);
        stage!(2, C3, [(A31, 0), (A32, 1)]);
        stage!(3, C4, [(A41, 0), (A43, 2)]);
        stage!(4, C5, [(A51, 0), (A53, 2), (A54, 3)]);
        stage!(5, C6, [(A61, 0), (A64, 3), (A65, 4)]);
        stage!(6, C7, [(A71, 0), (A74, 3), (A75, 4), (A76, 5)]);
        stage!(7, C8, [(A81, 0), (A84, 3), (A85, 4), (A86, 5), (A87, 6)]);
        stage!(8, C9, [(A91, 0), (A94, 3), (A95, 4), (A96, 5), (A97, 6), (A98, 7)]);
        stage!(
            9,
            C10,
            [(A101, 0), (A104, 3), (A105, 4), (A106, 5), (A107, 6), (A108, 7), (A109, 8)]
        );
        stage!(
            10,
            C11,
            [
                (A111, 0),
                (A114, 3),
                (A115, 4),
                (A116, 5),
                (A117, 6),
                (A118, 7),
                (A119, 8),
                (A1110, 9)
            ]
        );
        stage!(
            11,
            1.0,
            [
                (A121, 0),
                (A124, 3),
                (A125, 4),
                (A126, 5),
                (A127, 6),
                (A128, 7),
                (A129, 8),
                (A1210, 9),
                (A1211, 10)
            ]
        );
        self.stats.evaluations += 12;
        let s = self.settings;
        let (mut e5, mut e3) = (0.0, 0.0);
        for i in 0..n {
            let incr = B1 * k[0][i]
                + B6 * k[5][i]
                + B7 * k[6][i]
                + B8 * k[7][i]
                + B9 * k[8][i]
                + B10 * k[9][i]
                + B11 * k[10][i]
                + B12 * k[11][i];
            let yn = y[i] + h * incr;
            if !yn.is_finite() {
                return Err(failed(format!("integrator: non-finite state at t = {t}")));
            }
            self.ynew[i] = yn;
            let sk = s.atol + s.rtol * y[i].abs().max(yn.abs());
            let err3 = incr - BHH1 * k[0][i] - BHH2 * k[8][i] - BHH3 * k[11][i];
            let err5 = ER1 * k[0][i]
                + ER6 * k[5][i]
                + ER7 * k[6][i]
                + ER8 * k[7][i]
                + ER9 * k[8][i]
                + ER10 * k[9][i]
                + ER11 * k[10][i]
                + ER12 * k[11][i];
            e3 += (err3 / sk).powi(2);
            e5 += (err5 / sk).powi(2);
        }
        let mut deno = e5 + 0.01 * e3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        Ok(h.abs() * e5 / (n as f64 * deno).sqrt())
    }
}
