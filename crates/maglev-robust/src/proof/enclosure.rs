//! The rigorous enclosure of the post-fault closed loop on a box `B`.
//!
//! The post-fault state is `x = [c1, c2, ċ1, ċ2, i_j (working j), y1, y2,
//! ẏ1, ẏ2]`: the failed magnets' currents are not states; their forces enter
//! as a disturbance `w ≥ 0` ([`crate::proof::transient`]). With the law's
//! `u = u* + K e` (`e = x − x*`, `K = −α K'` on the module states) and the
//! chopper's `v = sat(u)`,
//!
//! `ė = [f(x* + e, v) − f(x*, u*)] + f(x*, u*) + G_w w`.
//!
//! The bracket is a sum, over the working magnets, of the increments of two
//! scalar functions of the model: the force `F_j(i_j, a_j)` and the current
//! rate `g_j(i_j, a_j, ȧ_j, v_j)`. Each increment is taken along a path that
//! changes one variable at a time — the force along `(i*, a*) → (i*, a) →
//! (i, a)`, the rate along `(i*, a*, 0, u*) → v → a → i → ȧ` — and each
//! step is, by the mean-value theorem, a derivative at an intermediate point
//! times that variable's increment (the force's current step in the secant
//! form `G'(ξ)(i + i*) Δi` of `F = G(i²)`). Every intermediate point lies in
//! `B × V` (`V` the voltage range the law can command on `B`, clipped to
//! `±U_dc`), so each coefficient lies in its interval hull over the
//! variables its step still lets vary, computed in outward-rounded interval
//! arithmetic on the real law (saturation, incremental inductance, back-EMF,
//! and the `v − R i` factor of the rate's gap and current steps away from
//! equilibrium). The voltage step's coefficient is `1/L_inc(i*, a*)` itself,
//! so the input matrix carries no uncertainty. Each hull `[θ]` becomes
//! `θ = θ_c + θ_r δ`, `|δ| ≤ 1`: a rank-one term `δ d fᵀ` (norm-bounded, one
//! S-procedure multiplier per `δ`). A polytope of hulls would need
//! `2^{5 n_w}` vertices per saturation vertex; the rank-one LFT needs one
//! multiplier per hull, so it is the description used. The voltage step
//! keeps `Δv_j = sat(u) − u*` as its factor: Hu–Lin puts
//! `Δv_j ∈ co{K_j e, H_j e}`.
//!
//! The car-body and spring rows are linear; the masses' spread scales whole
//! rows (`mobility ∝ 1/M` for a uniform beam, `I ∝ M`), so it enters as a
//! factor of those hulls. Intervals narrower than 1e-9 of their centre stay
//! in the (interval) centre matrix instead of getting a `δ`: the check
//! ([`crate::proof::check`]) proves the LMIs for every matrix in it.

use super::case::Spread;
use super::interval::Interval;
use crate::scaling::StateScaling;
use maglev_control::ModuleGain;
use maglev_model::contact::FORCE_FLOOR;
use maglev_model::module::ModuleModel;
use maglev_model::G;

/// The car body's box, in units of the beam's: the car moves more slowly
/// and further than the beam relative to the rail.
pub const CAR_BOX: f64 = 4.0;

/// An interval matrix, rows of entries.
pub type IMat = Vec<Vec<Interval>>;

pub fn izeros(r: usize, c: usize) -> IMat {
    vec![vec![Interval::point(0.0); c]; r]
}

/// The reduced post-fault state layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Working magnets (0-based), in state order.
    pub working: Vec<usize>,
}

impl Layout {
    pub fn nw(&self) -> usize {
        self.working.len()
    }
    pub fn n(&self) -> usize {
        8 + self.nw()
    }
    pub fn cur(&self, k: usize) -> usize {
        4 + k
    }
    pub fn y(&self, l: usize) -> usize {
        4 + self.nw() + l
    }
    pub fn yd(&self, l: usize) -> usize {
        6 + self.nw() + l
    }
    /// The box of `shape` (SI half-widths per state), each state widened
    /// to at least `fit ×` its entry of `reach` (e.g. the distance of the
    /// fault-instant state from the equilibrium) when given.
    pub fn boxed(&self, shape: BoxShape, reach: Option<(&[f64], f64)>) -> ProofBox {
        let mut half = vec![shape.gap; self.n()];
        for l in 0..2 {
            half[2 + l] = shape.rate;
            half[self.y(l)] = CAR_BOX * shape.gap;
            half[self.yd(l)] = CAR_BOX * shape.rate;
        }
        for k in 0..self.nw() {
            half[self.cur(k)] = shape.current;
        }
        if let Some((r, fit)) = reach {
            for (h, r) in half.iter_mut().zip(r) {
                *h = h.max(fit * r.abs());
            }
        }
        ProofBox { half }
    }

    /// The scaling `x_s = T x` of a box: each state in units of the box's
    /// half-width, so that the box is the unit cube and the LMI data are
    /// well scaled. The interval code applies the same diagonal `T` in
    /// outward-rounded arithmetic.
    pub fn scaling(&self, b: &ProofBox) -> StateScaling {
        StateScaling::new(&b.half.iter().map(|h| 1.0 / h).collect::<Vec<_>>())
    }

    /// Human names of the states.
    pub fn name(&self, s: usize) -> String {
        match s {
            0 | 1 => format!("c{}", s + 1),
            2 | 3 => format!("ċ{}", s - 1),
            _ if s < 4 + self.nw() => format!("i{}", self.working[s - 4] + 1),
            _ if s < 6 + self.nw() => format!("y{}", s - 3 - self.nw()),
            _ => format!("ẏ{}", s - 5 - self.nw()),
        }
    }
}

/// What a `δ` multiplies: a fixed row `fᵀ e` or the voltage increment of
/// working actuator `j` (`Δv_j`, vertex-dependent).
#[derive(Debug, Clone, PartialEq)]
pub enum Factor {
    State(Vec<Interval>),
    /// `Δv_j` times an exact power of two (the balance of `d` and `f`).
    Input(usize, f64),
}

/// One norm-bounded term `δ d (fᵀ e)`, `|δ| ≤ 1` (scaled coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct Delta {
    pub what: String,
    pub d: Vec<Interval>,
    pub f: Factor,
}

/// The post-fault closed loop on a box, in scaled coordinates:
/// for every `e ∈ B`, `f(x*+e, sat(u*+Ke)) − f(x*, u*) = A e + B Δv +
/// Σ δ_k d_k (f_kᵀ e or Δv_j)` for some `A ∈ [A]`, `B ∈ [B]`, `|δ_k| ≤ 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainSystem {
    pub layout: Layout,
    /// The coordinates of every matrix here and of the certificate.
    pub scaling: StateScaling,
    pub a: IMat,
    pub b: IMat,
    /// The law's feedback `K = −α K' T⁻¹` on the reduced state.
    pub k: IMat,
    pub deltas: Vec<Delta>,
    /// `ū_j = U_dc − |u*_j|` (lower bounds), the room of each working chopper.
    pub u_room: Vec<f64>,
    /// Half-widths of `B` in scaled coordinates; `None`: unconstrained (the
    /// car body, whose rows are linear).
    pub half: Vec<Option<f64>>,
    /// `f(x*, u*)` over the parameter spread (scaled).
    pub residual: Vec<Interval>,
    /// `G_w`: the failed magnets' lift (N, upward) into the scaled state.
    pub g_w: IMat,
    /// Lower bound of each magnet's gap over `B` (m).
    pub gap_min: [f64; 4],
}

/// The box around `x*` (SI half-widths of gaps, rates, working currents).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoxShape {
    /// End gaps (m).
    pub gap: f64,
    /// End gap rates (m/s).
    pub rate: f64,
    /// Working currents (A).
    pub current: f64,
}

impl BoxShape {
    pub fn scaled(self, s: f64) -> Self {
        Self {
            gap: self.gap * s,
            rate: self.rate * s,
            current: self.current * s,
        }
    }
}

/// The box `B = x* ± half` (SI half-widths per reduced state): part of the
/// certificate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProofBox {
    pub half: Vec<f64>,
}

/// Why a box cannot be enclosed.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxOutside(pub String);

/// The model's data as intervals (the parameter spread included).
pub(crate) struct Data {
    pub(crate) c: Interval,
    pub(crate) r: Interval,
    pub(crate) fs: Interval,
    /// `1/ρ` of beam and car masses (1 without spread).
    pub(crate) inv_rho_b: Interval,
    pub(crate) inv_rho_c: Interval,
    /// Nominal mobilities (beam: magnets → ends; beam ends → ends; car).
    pub(crate) mob: [[Interval; 4]; 2],
    pub(crate) ends: [[Interval; 2]; 2],
    pub(crate) car: [[Interval; 2]; 2],
    pub(crate) k: Interval,
    pub(crate) d: Interval,
    pub(crate) w: [[f64; 2]; 4],
    pub(crate) car_half_load: Interval,
    /// `ρ` of the car mass: the springs' static load is `ρ_C M_C g / 2`.
    pub(crate) rho_c: Interval,
}

fn mobility<const K: usize, const J: usize>(
    m: f64,
    inertia: f64,
    at: &[f64; K],
    from: &[f64; J],
) -> [[Interval; J]; K] {
    let (m, i) = (Interval::point(m), Interval::point(inertia));
    std::array::from_fn(|k| {
        std::array::from_fn(|j| m.recip() + Interval::point(at[k]) * Interval::point(from[j]) / i)
    })
}

fn spread_interval(rel: f64) -> Interval {
    Interval::new(1.0 - rel, 1.0 + rel)
}

impl Data {
    pub(crate) fn new(model: &ModuleModel, spread: &Spread) -> Self {
        Self::with_factors(
            model,
            [
                spread_interval(spread.force_constant),
                spread_interval(spread.beam_mass),
                spread_interval(spread.car_mass),
            ],
        )
    }

    /// The data for parameter factors `[C/C0, M_B/M_B0, M_C/M_C0]`.
    pub(crate) fn with_factors(model: &ModuleModel, f: [Interval; 3]) -> Self {
        let w = std::array::from_fn(|j| [model.weights[(j, 0)], model.weights[(j, 1)]]);
        Self {
            c: Interval::point(model.magnet.force_constant) * f[0],
            r: Interval::point(model.magnet.resistance),
            fs: Interval::point(model.magnet.saturation_force),
            inv_rho_b: f[1].recip(),
            inv_rho_c: f[2].recip(),
            mob: mobility(
                model.beam_mass,
                model.beam_inertia,
                &model.end_x,
                &model.magnet_x,
            ),
            ends: mobility(
                model.beam_mass,
                model.beam_inertia,
                &model.end_x,
                &model.end_x,
            ),
            car: mobility(
                model.car_mass,
                model.car_inertia,
                &model.end_x,
                &model.end_x,
            ),
            k: Interval::point(model.spring_stiffness),
            d: Interval::point(model.spring_damping),
            w,
            car_half_load: Interval::point(model.car_mass) * Interval::point(G) * 0.5,
            rho_c: f[2],
        }
    }

    /// `s = 1 + q⁴`, `q = C i²/(a² F_s)`, and `q³ C i/(a² F_s) = q⁴/i`.
    fn sat(&self, i: Interval, a: Interval) -> (Interval, Interval, Interval) {
        let ca = self.c / a.sqr();
        let q = ca * i.sqr() / self.fs;
        let q2 = q.sqr();
        let q4 = q2.sqr();
        let q4_over_i = q2 * q * ca * i / self.fs;
        (Interval::point(1.0) + q4, q4, q4_over_i)
    }

    /// `∂F/∂i`, `∂F/∂a` of `F = C i²/a² s^(−1/4)`.
    pub(crate) fn force_partials(&self, i: Interval, a: Interval) -> (Interval, Interval) {
        let (s, _, _) = self.sat(i, a);
        let s54 = s.sqrt().sqrt().recip() / s;
        let two_c = self.c * 2.0;
        let ki = two_c * i / a.sqr() * s54;
        let kz = two_c * i.sqr() / (a.sqr() * a) * s54;
        (ki, -kz)
    }

    /// `F`, as a function of `(i, a)`.
    pub(crate) fn force(&self, i: Interval, a: Interval) -> Interval {
        let (s, _, _) = self.sat(i, a);
        self.c * i.sqr() / a.sqr() * s.sqrt().sqrt().recip()
    }

    /// The force's increments along `(i*, a*) → (i*, a) → (i, a)`, each in
    /// secant form. At fixed `i*`, `F = H(1/a²)` with
    /// `H'(w) = C i*² s^(−5/4)`, so `F(i*, a) − F(i*, a*) =
    /// −H'(ξ) (a + a*)/(a² a*²) Δa`; at fixed `a`, `F = G(i²)` with
    /// `G'(u) = (C/a²) s^(−5/4)`, so `F(i, a) − F(i*, a) = G'(ξ)(i + i*) Δi`
    /// (`ξ` between the end values, so `s` over the box). The sums `a + a*`,
    /// `i + i*` halve the relative width of the plain partials' `a`, `i`.
    /// Returns `(θ_a, θ_i)`.
    pub(crate) fn force_steps(
        &self,
        i_star: Interval,
        i: Interval,
        a_star: Interval,
        a: Interval,
    ) -> (Interval, Interval) {
        let s54 = |s: Interval| s.sqrt().sqrt().recip() / s;
        let (s_a, _, _) = self.sat(i_star, a);
        let da = -(self.c * i_star.sqr() * s54(s_a) * (a + a_star) / (a.sqr() * a_star.sqr()));
        let (s, _, _) = self.sat(i, a);
        let di = self.c / a.sqr() * s54(s) * (i + i_star);
        (da, di)
    }

    /// The current rate's increments along `(i*, a*, 0, u*) → (i*, a*, 0, v)
    /// → (i*, a, 0, v) → (i, a, 0, v) → (i, a, ȧ, v)`: `∂g/∂v = 1/L_inc`
    /// at the equilibrium point itself, `∂g/∂a` at `i = i*`, `ȧ = 0`,
    /// `∂g/∂i` at `ȧ = 0`, and the exact `i/a` of the term linear in `ȧ`.
    /// Returns `(θ_v, θ_a, θ_i, θ_ȧ)`.
    pub(crate) fn rate_steps(
        &self,
        i_star: Interval,
        i: Interval,
        a_star: Interval,
        a: Interval,
        v: Interval,
    ) -> [Interval; 4] {
        let (inv_l, _) = self.inv_inductance(i_star, a_star);
        let zero = Interval::point(0.0);
        let [_, da, _, _] = self.rate_partials(i_star, a, zero, v);
        let [di, _, dadot, _] = self.rate_partials(i, a, zero, v);
        [inv_l, da, di, dadot]
    }

    /// `1/L_inc = a/(2C) s^(9/8)` and `s^(1/8)`.
    pub(crate) fn inv_inductance(&self, i: Interval, a: Interval) -> (Interval, Interval) {
        let (s, _, _) = self.sat(i, a);
        let s8 = s.sqrt().sqrt().sqrt();
        (a / (self.c * 2.0) * s * s8, s8)
    }

    /// Partials of `g = (v − R i)/L_inc + (i/a) ȧ`: `(∂i, ∂a, ∂ȧ, ∂v)`.
    pub(crate) fn rate_partials(
        &self,
        i: Interval,
        a: Interval,
        a_dot: Interval,
        v: Interval,
    ) -> [Interval; 4] {
        let (s, q4, q4_over_i) = self.sat(i, a);
        let s8 = s.sqrt().sqrt().sqrt();
        let two_c = self.c * 2.0;
        let drive = v - self.r * i;
        let di = a / two_c * s8 * (-(self.r * s) + drive * q4_over_i * 9.0) + a_dot / a;
        let da = drive / two_c * s8 * (Interval::point(1.0) - q4 * 8.0) - i * a_dot / a.sqr();
        let dadot = i / a;
        let dv = a / two_c * s * s8;
        [di, da, dadot, dv]
    }
}

/// Adds `θ (Σ_r d_r e_r)(Σ_c f_c e_cᵀ)` to the system: the centre into `a`,
/// the rest as a `δ` when wider than 1e-9 of the centre.
struct Builder {
    t: Vec<f64>,
    a: IMat,
    b: IMat,
    deltas: Vec<Delta>,
}

impl Builder {
    fn split(theta: Interval) -> (Interval, Option<f64>) {
        let (c, r) = theta.mid_rad();
        if r <= 1e-9 * c.abs() {
            (theta, None)
        } else {
            (Interval::point(c), Some(r))
        }
    }

    fn term(
        &mut self,
        what: String,
        theta: Interval,
        d: &[(usize, Interval)],
        f: &[(usize, Interval)],
    ) {
        let (centre, rad) = Self::split(theta);
        for &(r, dr) in d {
            for &(c, fc) in f {
                let v = centre * dr * fc * self.t[r] / self.t[c];
                self.a[r][c] = self.a[r][c] + v;
            }
        }
        if let Some(rad) = rad {
            let n = self.t.len();
            let mut dv = vec![Interval::point(0.0); n];
            for &(r, dr) in d {
                dv[r] = dv[r] + dr * rad * self.t[r];
            }
            let mut fv = vec![Interval::point(0.0); n];
            for &(c, fc) in f {
                fv[c] = fv[c] + fc / self.t[c];
            }
            // Balance |d| and |f| by a power of two (exact), for the
            // solver's conditioning: δ d fᵀ is unchanged.
            let dn = dv.iter().map(|v| v.mag()).fold(0.0, f64::max);
            let fnorm = fv.iter().map(|v| v.mag()).fold(0.0, f64::max);
            if dn > 0.0 && fnorm > 0.0 {
                let p = 2f64.powi((0.5 * (fnorm / dn).log2()).round() as i32);
                dv.iter_mut().for_each(|v| *v = *v * p);
                fv.iter_mut().for_each(|v| *v = *v / p);
            }
            self.deltas.push(Delta {
                what,
                d: dv,
                f: Factor::State(fv),
            });
        }
    }

    fn input(&mut self, what: String, theta: Interval, row: usize, j: usize, kn: f64) {
        let (centre, rad) = Self::split(theta);
        self.b[row][j] = self.b[row][j] + centre * self.t[row];
        if let Some(rad) = rad {
            let mut dv = vec![Interval::point(0.0); self.t.len()];
            // Balanced against the feedback row it multiplies (|K_j| ~ `kn`).
            let d = Interval::point(rad) * self.t[row];
            let p = 2f64.powi((0.5 * (kn / d.mag()).log2()).round() as i32);
            dv[row] = d * p;
            self.deltas.push(Delta {
                what,
                d: dv,
                f: Factor::Input(j, 1.0 / p),
            });
        }
    }
}

/// The post-fault equilibrium the box is centred on (SI, reduced layout:
/// car `y* = c*`) and the law's voltages there.
#[derive(Debug, Clone, PartialEq)]
pub struct Centre {
    pub x: Vec<f64>,
    pub u: Vec<f64>,
}

/// The law `U = bias − α K' (x − x_ref)` restricted to the working magnets.
pub struct LawData<'a> {
    pub gain: &'a ModuleGain,
    pub alpha: f64,
    pub bias: [f64; 4],
    pub reference: [f64; 8],
}

impl<'a> LawData<'a> {
    /// The weighted law `α K'` about the model's nominal operating point,
    /// biased by its holding voltages (seed 001's law, as the simulation
    /// runs it).
    pub fn of(model: &ModuleModel, gain: &'a ModuleGain, alpha: f64) -> Self {
        let op = model.nominal_point();
        let hv = model.holding_voltage(&op);
        let xr = model.state_at(&op);
        Self {
            gain,
            alpha,
            bias: [hv[0], hv[1], hv[2], hv[3]],
            reference: std::array::from_fn(|l| xr[l]),
        }
    }
}

/// The chopper voltages an enclosure covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Voltages {
    /// What the law commands on the box, within `±U_dc`: an enclosure of
    /// that law's loop.
    Commanded,
    /// Anywhere in `±U_dc`: an enclosure that holds for every saturating
    /// gain (the law's `K` and `u*` are still those of the law).
    AnyGain,
}

/// Encloses the loop on the box `bx` around `centre`.
pub fn enclose(
    model: &ModuleModel,
    law: &LawData<'_>,
    layout: &Layout,
    centre: &Centre,
    bx: &ProofBox,
    dc_voltage: f64,
    spread: &Spread,
) -> Result<UncertainSystem, BoxOutside> {
    enclose_covering(
        model,
        law,
        layout,
        centre,
        bx,
        dc_voltage,
        spread,
        Voltages::Commanded,
    )
}

/// [`enclose`] over the chopper voltages `voltages`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn enclose_covering(
    model: &ModuleModel,
    law: &LawData<'_>,
    layout: &Layout,
    centre: &Centre,
    bx: &ProofBox,
    dc_voltage: f64,
    spread: &Spread,
    voltages: Voltages,
) -> Result<UncertainSystem, BoxOutside> {
    let n = layout.n();
    let nw = layout.nw();
    let scaling = layout.scaling(bx);
    let h = &bx.half;
    let t: Vec<f64> = scaling.diagonal().iter().copied().collect();
    let data = Data::new(model, spread);
    let x = &centre.x;
    let pm = |c: f64, r: f64| Interval::around(c, r);
    let c_box = [pm(x[0], h[0]), pm(x[1], h[1])];
    let gap = |j: usize, v: &[Interval; 2]| v[0] * data.w[j][0] + v[1] * data.w[j][1];
    let gaps: [Interval; 4] = std::array::from_fn(|j| gap(j, &c_box));
    let skid = model.contact.skid_gap.m();
    for (j, g) in gaps.iter().enumerate() {
        if g.lo <= FORCE_FLOOR {
            return Err(BoxOutside(format!(
                "the box reaches magnet {}'s gap {:.3} mm, below the force floor",
                j + 1,
                g.lo * 1e3
            )));
        }
    }
    if c_box.iter().any(|c| c.hi >= skid) {
        return Err(BoxOutside("the box reaches the skids".to_owned()));
    }
    // In scaled units every half-width is 1 (up to the rounding of 1/h·h,
    // taken downward). The car rows are linear and exact: no enclosure needs
    // their bound, but a bounded ellipsoid keeps the LMIs well posed.
    let half: Vec<Option<f64>> = (0..n)
        .map(|s| Some((Interval::point(h[s]) * t[s]).lo))
        .collect();
    let mut k = izeros(nw, n);
    let mut u_room = vec![0.0; nw];
    let mut b = Builder {
        t: t.clone(),
        a: izeros(n, n),
        b: izeros(n, nw),
        deltas: Vec::new(),
    };
    let cur_box: Vec<Interval> = (0..nw)
        .map(|kk| pm(x[layout.cur(kk)], h[layout.cur(kk)]))
        .collect();
    for (kk, &j) in layout.working.iter().enumerate() {
        if cur_box[kk].lo <= 0.0 {
            return Err(BoxOutside(format!(
                "the box reaches zero current in magnet {}",
                j + 1
            )));
        }
        // Exact K entries: −α K'_jl is one rounded product.
        let mut kappa = 0.0;
        for s in 0..n {
            let ks = Interval::point(-law.alpha) * Interval::point(k_si_exact(law, layout, kk, s));
            k[kk][s] = ks / t[s];
            if let Some(h) = half[s] {
                kappa += (ks / t[s]).mag() * h;
            }
        }
        // Rounding of κ's sum: one relative ulp per term.
        let kappa = kappa * (1.0 + 4.0 * n as f64 * f64::EPSILON);
        let u = law_voltage(law, layout, x, kk);
        if u.mag() >= dc_voltage {
            return Err(BoxOutside(format!(
                "the law saturates at rest in magnet {}",
                j + 1
            )));
        }
        let all = Interval::new(-dc_voltage, dc_voltage);
        let v_range = match voltages {
            Voltages::AnyGain => all,
            Voltages::Commanded => Interval::new(u.lo - kappa, u.hi + kappa)
                .intersect(all)
                .expect("u* lies within ±U_dc"),
        };
        u_room[kk] = (Interval::point(dc_voltage) - Interval::point(u.mag())).lo;
        let a_j = gaps[j];
        let i_j = cur_box[kk];
        // Increments along the path (i*, a*) → (i*, a) → (i, a) for the
        // force and (i*, a*, 0, u*) → v → a → i → ȧ for the current rate:
        // each step's coefficient is a hull over fewer box variables than the
        // plain mean-value partials (see `Data::force_steps`).
        let i_star = Interval::point(x[layout.cur(kk)]);
        let a_star = gap(j, &[Interval::point(x[0]), Interval::point(x[1])]);
        let (dfa, dfi) = data.force_steps(i_star, i_j, a_star, a_j);
        let name = |s: &str| format!("{s} of magnet {}", j + 1);
        let rows_f: Vec<(usize, Interval)> = (0..2).map(|r| (2 + r, -data.mob[r][j])).collect();
        let col_c: Vec<(usize, Interval)> =
            (0..2).map(|l| (l, Interval::point(data.w[j][l]))).collect();
        let col_cd: Vec<(usize, Interval)> = (0..2)
            .map(|l| (2 + l, Interval::point(data.w[j][l])))
            .collect();
        let ci = layout.cur(kk);
        let one = Interval::point(1.0);
        b.term(name("∂F/∂i"), dfi * data.inv_rho_b, &rows_f, &[(ci, one)]);
        b.term(name("∂F/∂a"), dfa * data.inv_rho_b, &rows_f, &col_c);
        let [gv, ga, gi, gad] = data.rate_steps(i_star, i_j, a_star, a_j, v_range);
        b.term(name("∂(di/dt)/∂i"), gi, &[(ci, one)], &[(ci, one)]);
        b.term(name("∂(di/dt)/∂a"), ga, &[(ci, one)], &col_c);
        b.term(name("∂(di/dt)/∂ȧ"), gad, &[(ci, one)], &col_cd);
        let kn = k[kk].iter().map(|v| v.mag()).fold(0.0, f64::max);
        b.input(name("∂(di/dt)/∂v"), gv, ci, kk, kn);
    }
    // Kinematics.
    let one = Interval::point(1.0);
    b.term("ċ".into(), one, &[(0, one)], &[(2, one)]);
    b.term("ċ".into(), one, &[(1, one)], &[(3, one)]);
    b.term(
        "ẏ".into(),
        one,
        &[(layout.y(0), one)],
        &[(layout.yd(0), one)],
    );
    b.term(
        "ẏ".into(),
        one,
        &[(layout.y(1), one)],
        &[(layout.yd(1), one)],
    );
    // Springs: force on the beam end l (down) k(y_l − c_l) + d(ẏ_l − ċ_l).
    for r in 0..2 {
        let mut f_beam = Vec::new();
        let mut f_car = Vec::new();
        for l in 0..2 {
            let e = data.ends[r][l];
            let cm = data.car[r][l];
            for (col, coef) in [
                (layout.y(l), data.k),
                (l, -data.k),
                (layout.yd(l), data.d),
                (2 + l, -data.d),
            ] {
                f_beam.push((col, e * coef));
                f_car.push((col, -(cm * coef)));
            }
        }
        b.term(
            format!("springs on end {}", r + 1),
            data.inv_rho_b,
            &[(2 + r, one)],
            &f_beam,
        );
        b.term(
            format!("springs on the car at end {}", r + 1),
            data.inv_rho_c,
            &[(layout.yd(r), one)],
            &f_car,
        );
    }
    // The residual f(x*, u*) over the spread.
    let mut residual = vec![Interval::point(0.0); n];
    for r in 0..2 {
        let mut acc = Interval::point(0.0);
        for l in 0..2 {
            acc = acc + data.ends[r][l] * data.car_half_load * data.rho_c;
        }
        for (kk, &j) in layout.working.iter().enumerate() {
            let a_j = gap(j, &[Interval::point(x[0]), Interval::point(x[1])]);
            let f = data.force(Interval::point(x[layout.cur(kk)]), a_j);
            acc = acc - data.mob[r][j] * f;
        }
        residual[2 + r] = (Interval::point(G) + acc * data.inv_rho_b) * t[2 + r];
        // Car at y* = c*: springs carry M_C g/2 each, and ρ_C cancels.
        let mut car = Interval::point(G);
        for l in 0..2 {
            car = car - data.car[r][l] * data.car_half_load;
        }
        residual[layout.yd(r)] = car * t[layout.yd(r)];
    }
    for (kk, &j) in layout.working.iter().enumerate() {
        let ci = layout.cur(kk);
        let a_j = gap(j, &[Interval::point(x[0]), Interval::point(x[1])]);
        let i = Interval::point(x[ci]);
        let u = law_voltage(law, layout, x, kk);
        let (inv_l, _) = data.inv_inductance(i, a_j);
        residual[ci] = (u - data.r * i) * inv_l * t[ci];
    }
    // Failed magnets' lift into the accelerations.
    let failed: Vec<usize> = (0..4).filter(|j| !layout.working.contains(j)).collect();
    let mut g_w = izeros(n, failed.len());
    for (m, &j) in failed.iter().enumerate() {
        for r in 0..2 {
            g_w[2 + r][m] = -(data.mob[r][j] * data.inv_rho_b) * t[2 + r];
        }
    }
    Ok(UncertainSystem {
        layout: layout.clone(),
        scaling,
        a: b.a,
        b: b.b,
        k,
        deltas: b.deltas,
        u_room,
        half,
        residual,
        g_w,
        gap_min: gaps.map(|g| g.lo),
    })
}

/// The law's voltage at the reduced state `x` for working magnet `kk`,
/// `bias_j − α K'_j (x − x_ref)` in interval arithmetic (failed currents 0).
pub fn law_voltage(law: &LawData<'_>, layout: &Layout, x: &[f64], kk: usize) -> Interval {
    let j = layout.working[kk];
    let mut u = Interval::point(law.bias[j]);
    for l in 0..8 {
        let xl = if l < 4 {
            x[l]
        } else {
            layout
                .working
                .iter()
                .position(|&w| w == l - 4)
                .map_or(0.0, |p| x[layout.cur(p)])
        };
        let dx = Interval::point(xl) - Interval::point(law.reference[l]);
        u = u - Interval::point(law.alpha) * Interval::point(law.gain[(j, l)]) * dx;
    }
    u
}

/// `K'_{j s}` of the law for reduced state `s` (0 for car states and other
/// magnets' currents).
pub(crate) fn k_si_exact(law: &LawData<'_>, layout: &Layout, kk: usize, s: usize) -> f64 {
    let j = layout.working[kk];
    if s < 4 {
        law.gain[(j, s)]
    } else if s < 4 + layout.nw() {
        law.gain[(j, 4 + layout.working[s - 4])]
    } else {
        0.0
    }
}

/// The lift the failed magnet `j` gave at the fault instant, and its flux
/// linkage (interval, over the spread): `F0 = ψ0²/(4C)`.
pub fn failed_flux(
    model: &ModuleModel,
    spread: &Spread,
    i: Interval,
    a: Interval,
) -> (Interval, Interval) {
    let data = Data::new(model, spread);
    let f = data.force(i, a);
    // ψ = 2 √(C F) (F = ψ²/(4C)).
    let psi = (data.c * f).sqrt() * 2.0;
    (f, psi)
}

/// `2C` over the spread (for the freewheel decay rate `R a_min / (2C)`).
pub fn two_c(model: &ModuleModel, spread: &Spread) -> Interval {
    Data::new(model, spread).c * 2.0
}
