//! The enclosure of the post-fault loop on one box, term by term.

use super::data::Data;
use super::law::{k_si_exact, law_voltage, LawData};
use super::layout::{BoxOutside, Centre, Layout, ProofBox};
use super::system::{izeros, Delta, Factor, IMat, UncertainSystem};
use crate::proof::case::Spread;
use crate::proof::interval::Interval;
use maglev_model::contact::FORCE_FLOOR;
use maglev_model::module::ModuleModel;
use maglev_model::G;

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

/// What the working choppers can apply after the fault: `±U_dc`, except
/// that a bridge with one switch shorted can no longer reverse its voltage
/// (`0..+U_dc`: the other switch still chops, the shorted one keeps the
/// freewheel path closed).
#[derive(Debug, Clone, PartialEq)]
pub struct Bridges {
    pub dc_voltage: f64,
    /// Working magnets (0-based) whose bridge can only apply `0..+U_dc`.
    pub one_way: Vec<usize>,
}

impl Bridges {
    /// Every bridge healthy: `±U_dc`.
    pub fn full(dc_voltage: f64) -> Self {
        Self {
            dc_voltage,
            one_way: Vec::new(),
        }
    }

    /// The voltage range of magnet `j`'s bridge.
    pub fn range(&self, j: usize) -> Interval {
        let lo = if self.one_way.contains(&j) {
            0.0
        } else {
            -self.dc_voltage
        };
        Interval::new(lo, self.dc_voltage)
    }
}

/// Encloses the loop on the box `bx` around `centre`, over the chopper
/// voltages `voltages` within what the `bridges` can apply.
#[allow(clippy::too_many_arguments)]
pub fn enclose(
    model: &ModuleModel,
    law: &LawData<'_>,
    layout: &Layout,
    centre: &Centre,
    bx: &ProofBox,
    bridges: &Bridges,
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
    // Centred on each parameter's own equilibrium, the ellipsoid around
    // any of them must stay in the box: its half-widths shrink by how far
    // those equilibria lie from the box's centre.
    let star: Vec<Interval> = match &centre.per_parameter {
        Some(z) => z.clone(),
        None => x.iter().map(|&v| Interval::point(v)).collect(),
    };
    let mut half: Vec<Option<f64>> = Vec::with_capacity(n);
    for s in 0..n {
        let room = match &centre.per_parameter {
            Some(z) => {
                let off = (z[s] - Interval::point(x[s])).mag();
                (Interval::point(h[s]) - Interval::point(off)).lo
            }
            None => h[s],
        };
        if room <= 0.0 {
            return Err(BoxOutside(format!(
                "the box does not hold the equilibria over the parameter spread in {}",
                layout.name(s)
            )));
        }
        half.push(Some((Interval::point(room) * t[s]).lo));
    }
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
        // Exact K entries: −α K'_jl is one rounded product. `κ` bounds
        // `|K_j (x − x̂)|` over the whole box (scaled half-widths 1), which
        // holds the ellipsoid around every plant's equilibrium.
        let mut kappa = 0.0;
        for s in 0..n {
            let ks = Interval::point(-law.alpha) * Interval::point(k_si_exact(law, layout, kk, s));
            k[kk][s] = ks / t[s];
            kappa += (ks / t[s]).mag() * (Interval::point(h[s]) * t[s]).lo;
        }
        // Rounding of κ's sum: one relative ulp per term.
        let kappa = kappa * (1.0 + 4.0 * n as f64 * f64::EPSILON);
        let u = law_voltage(law, layout, x, kk);
        // The equilibria's voltages u*(θ), for the room to the limits: at
        // each parameter's own equilibrium the coil's balance is `u* = R i*`,
        // far narrower than the law evaluated over Krawczyk's box.
        let u_star = match &centre.per_parameter {
            Some(z) => data.law.r * z[layout.cur(kk)],
            None => u,
        };
        let all = bridges.range(j);
        if u_star.lo <= all.lo || u_star.hi >= all.hi {
            return Err(BoxOutside(format!(
                "the law saturates at rest in magnet {}",
                j + 1
            )));
        }
        let v_range = match voltages {
            Voltages::AnyGain => all,
            Voltages::Commanded => Interval::new(u.lo - kappa, u.hi + kappa)
                .intersect(all)
                .expect("u* lies within the bridge's range"),
        };
        // The room to the nearer limit: Hu–Lin's `|H_j e| ≤ ū_j` then
        // keeps `sat(u* + K_j e) − u*` in `co{K_j e, H_j e}` for either.
        u_room[kk] = (Interval::point(u_star.lo) - Interval::point(all.lo))
            .lo
            .min((Interval::point(all.hi) - Interval::point(u_star.hi)).lo);
        let a_j = gaps[j];
        let i_j = cur_box[kk];
        // Increments along the path (i*, a*) → (i*, a) → (i, a) for the
        // force and (i*, a*, 0, u*) → v → a → i → ȧ for the current rate:
        // each step's coefficient is a hull over fewer box variables than the
        // plain mean-value partials (see `Data::force_steps`).
        let i_star = star[layout.cur(kk)];
        let a_star = gap(j, &[star[0], star[1]]);
        let (dfa, dfi) = data.law.force_steps(i_star, i_j, a_star, a_j);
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
        let [gv, ga, gi, gad] = data.law.rate_steps(i_star, i_j, a_star, a_j, v_range);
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
    // The residual f(x*, u*) over the spread. Centred on each parameter's
    // own equilibrium, the beam's and the coils' rows vanish there (the
    // equations Krawczyk's box solves); the car's rows do not depend on it.
    let centred = centre.per_parameter.is_some();
    let mut residual = vec![Interval::point(0.0); n];
    for r in 0..2 {
        if !centred {
            let mut acc = Interval::point(0.0);
            for l in 0..2 {
                acc = acc + data.ends[r][l] * data.car_half_load * data.rho_c;
            }
            for (kk, &j) in layout.working.iter().enumerate() {
                let a_j = gap(j, &[Interval::point(x[0]), Interval::point(x[1])]);
                let f = data.law.force(Interval::point(x[layout.cur(kk)]), a_j);
                acc = acc - data.mob[r][j] * f;
            }
            residual[2 + r] = (Interval::point(G) + acc * data.inv_rho_b) * t[2 + r];
        }
        // Car at y* = c*: springs carry M_C g/2 each, and ρ_C cancels.
        let mut car = Interval::point(G);
        for l in 0..2 {
            car = car - data.car[r][l] * data.car_half_load;
        }
        residual[layout.yd(r)] = car * t[layout.yd(r)];
    }
    if !centred {
        for (kk, &j) in layout.working.iter().enumerate() {
            let ci = layout.cur(kk);
            let a_j = gap(j, &[Interval::point(x[0]), Interval::point(x[1])]);
            let i = Interval::point(x[ci]);
            let u = law_voltage(law, layout, x, kk);
            let (inv_l, _) = data.law.inv_inductance(i, a_j);
            residual[ci] = (u - data.law.r * i) * inv_l * t[ci];
        }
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
