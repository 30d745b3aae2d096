//! What a run comes to, per suspension point: gap range, peak current and
//! voltage, contacts, whether it settled, and the verdict.

use crate::vehicle::Vehicle;
use crate::wide::with_avx;
use maglev_model::units::{Current, Gap, Time, Voltage};
use serde::Serialize;
use std::collections::VecDeque;
use std::fmt;

/// How a suspension point ended the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Levitated,
    /// Resting on its landing skid at the end.
    LandedOnSkids,
    /// A magnet of the point struck the rail during the run.
    RailStrike,
    /// The simulation diverged here.
    Diverged,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Levitated => "levitated",
            Verdict::LandedOnSkids => "landed on skids",
            Verdict::RailStrike => "rail strike",
            Verdict::Diverged => "diverged",
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How the run as a whole ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Completed,
    Interrupted,
    Diverged,
}

/// One suspension point (a module end, or a single point) over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointSummary {
    pub name: String,
    /// Module index (into the layout's modules).
    pub module: usize,
    /// Smallest and largest gap of the point's magnets.
    pub min_gap: Gap,
    pub max_gap: Gap,
    /// Gap at the point's sensor at the end.
    pub final_gap: Gap,
    /// Largest coil current and largest chopper voltage magnitude.
    pub max_current: Current,
    pub max_voltage: Voltage,
    /// Number of landings on the skid and of rail strikes.
    pub skid_contacts: usize,
    pub rail_contacts: usize,
    /// The sensor gap stayed within [`SETTLE_BAND`] over the final window.
    pub settled: bool,
    pub verdict: Verdict,
}

/// The whole run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub name: String,
    /// Simulated time reached.
    pub time: Time,
    /// Planned duration.
    pub duration: Time,
    pub outcome: Outcome,
    pub points: Vec<PointSummary>,
}

impl Summary {
    /// Whether every point is still levitated.
    pub fn all_levitated(&self) -> bool {
        self.points.iter().all(|p| p.verdict == Verdict::Levitated)
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {:?} at t = {:.4} s of {:.4} s",
            self.name,
            self.outcome,
            self.time.s(),
            self.duration.s()
        )?;
        for p in &self.points {
            writeln!(
                f,
                "{:<16} gap {:7.3}..{:7.3} mm  i_max {:7.2} A  |v|_max {:6.1} V  skid {} rail {}  {}{}",
                p.name,
                p.min_gap.mm(),
                p.max_gap.mm(),
                p.max_current.a(),
                p.max_voltage.v(),
                p.skid_contacts,
                p.rail_contacts,
                p.verdict,
                if p.settled { ", settled" } else { "" }
            )?;
        }
        Ok(())
    }
}

/// Peak-to-peak sensor-gap variation (m) over the final window below which a
/// levitated point counts as settled: 0.1 mm, about 1 % of the nominal gap
/// and well above the millivolt-level PWM ripple's effect on the gap.
pub const SETTLE_BAND: f64 = 1e-4;
/// Final window for the settling test: the last 20 % of the run, at most 0.2 s.
const SETTLE_WINDOW: f64 = 0.2;
/// History resolution of the sensor gaps for the settling test (s).
pub(crate) const HISTORY_STEP: f64 = 1e-3;
/// A point whose sensor gap is this close to the skid gap at the end rests on
/// its skid (m): the skids give by the contact slop only.
const LANDED_MARGIN: f64 = 2e-4;

#[derive(Debug, Clone)]
struct PointStats {
    name: String,
    module: usize,
    /// Global magnet indices of the point.
    magnets: std::ops::Range<usize>,
    sensor: usize,
    skid_contacts: usize,
    rail_contacts: usize,
    on_skid: bool,
    diverged: bool,
    /// The sensor gap every [`HISTORY_STEP`] over the last
    /// [`SETTLE_WINDOW`] (plus one step): all the settling test and the
    /// final gap read, so a point holds at most [`HISTORY_LEN`] samples
    /// however long the run.
    history: VecDeque<(f64, f64)>,
}

/// The most samples a point's history holds: one per [`HISTORY_STEP`] over
/// [`SETTLE_WINDOW`], with two to spare for the window's ends.
pub const HISTORY_LEN: usize = (SETTLE_WINDOW / HISTORY_STEP) as usize + 3;

/// One magnet's extremes over the run so far.
#[derive(Debug, Clone, Copy)]
struct Extremes {
    min_gap: Gap,
    max_gap: Gap,
    max_current: Current,
    max_voltage: Voltage,
}

impl Extremes {
    const NONE: Extremes = Extremes {
        min_gap: Gap::from_m(f64::INFINITY),
        max_gap: Gap::from_m(f64::NEG_INFINITY),
        max_current: Current::ZERO,
        max_voltage: Voltage::ZERO,
    };

    fn merge(self, other: Extremes) -> Extremes {
        Extremes {
            min_gap: self.min_gap.min(other.min_gap),
            max_gap: self.max_gap.max(other.max_gap),
            max_current: self.max_current.max(other.max_current),
            max_voltage: self.max_voltage.max(other.max_voltage),
        }
    }
}

/// Every magnet's [`Extremes`], one array per quantity (the loop over the
/// magnets at every step runs on them four at a time).
#[derive(Debug, Clone)]
struct MagnetExtremes {
    min_gap: Vec<f64>,
    max_gap: Vec<f64>,
    max_current: Vec<f64>,
    /// The largest `|∫ v dt|` over an electrical step (V·s): divided by the
    /// step at the end it is the largest `|v|`, to the bit, since a
    /// correctly rounded division keeps the order of what it divides.
    max_volt_seconds: Vec<f64>,
}

impl MagnetExtremes {
    fn new(n: usize) -> Self {
        let none = Extremes::NONE;
        Self {
            min_gap: vec![none.min_gap.m(); n],
            max_gap: vec![none.max_gap.m(); n],
            max_current: vec![none.max_current.a(); n],
            max_volt_seconds: vec![none.max_voltage.v(); n],
        }
    }

    /// Takes in every magnet's gap (m), current (A) and `∫ v dt` (V·s)
    /// over an electrical step.
    #[inline(always)]
    fn observe(&mut self, gap: &[f64], current: &[f64], voltage: &[f64]) {
        // Slices of one length, so that the loop indexes them unchecked.
        let n = self.min_gap.len();
        let (gap, current, voltage) = (&gap[..n], &current[..n], &voltage[..n]);
        let (min_gap, max_gap) = (&mut self.min_gap[..n], &mut self.max_gap[..n]);
        let max_current = &mut self.max_current[..n];
        let max_voltage = &mut self.max_volt_seconds[..n];
        for g in 0..n {
            min_gap[g] = min_gap[g].min(gap[g]);
            max_gap[g] = max_gap[g].max(gap[g]);
            max_current[g] = max_current[g].max(current[g]);
            max_voltage[g] = max_voltage[g].max(voltage[g].abs());
        }
    }

    /// Magnet `g`'s extremes, of electrical steps `dt` (s).
    fn of(&self, g: usize, dt: f64) -> Extremes {
        Extremes {
            min_gap: Gap::from_m(self.min_gap[g]),
            max_gap: Gap::from_m(self.max_gap[g]),
            max_current: Current::from_a(self.max_current[g]),
            max_voltage: Voltage::from_v(self.max_volt_seconds[g] / dt),
        }
    }
}

/// Builds the [`Summary`] from every step of a run.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    name: String,
    duration: f64,
    /// The electrical step (s).
    dt: f64,
    skid_gap: f64,
    points: Vec<PointStats>,
    /// Each magnet's extremes, kept per magnet in one flat loop at every
    /// step and gathered into its point's at the end: `min` and `max`
    /// (which a NaN loses) give the same whatever the grouping.
    extremes: MagnetExtremes,
    /// Point index of each (module, local magnet) and (module, skid).
    point_of_magnet: Vec<Vec<usize>>,
    next_history: f64,
}

impl SummaryBuilder {
    /// The summary of a run of `duration` in electrical steps `dt` (s).
    pub fn new(name: &str, vehicle: &Vehicle, duration: f64, dt: f64) -> Self {
        let offsets = vehicle.magnet_offsets();
        let mut points = Vec::new();
        let mut point_of_magnet = Vec::new();
        for (c, carrier) in vehicle.carriers.iter().enumerate() {
            let mut of = vec![0; carrier.magnet_x.len()];
            for p in &carrier.points {
                for j in p.magnets.clone() {
                    of[j] = points.len();
                }
                points.push(PointStats {
                    name: p.name.clone(),
                    module: c,
                    magnets: offsets[c] + p.magnets.start..offsets[c] + p.magnets.end,
                    sensor: offsets[c] + p.sensor,
                    skid_contacts: 0,
                    rail_contacts: 0,
                    on_skid: false,
                    diverged: false,
                    history: VecDeque::with_capacity(HISTORY_LEN),
                });
            }
            point_of_magnet.push(of);
        }
        Self {
            name: name.to_owned(),
            duration,
            dt,
            skid_gap: vehicle.skid_gap.m(),
            points,
            extremes: MagnetExtremes::new(vehicle.magnet_count()),
            point_of_magnet,
            next_history: 0.0,
        }
    }

    /// The point a magnet of a module belongs to.
    pub fn point_of(&self, module: usize, magnet: usize) -> usize {
        self.point_of_magnet[module][magnet]
    }

    /// The point of skid `k` of a module: the skids sit under the points,
    /// in order.
    pub fn point_of_skid(&self, module: usize, skid: usize) -> usize {
        let first = self.point_of_magnet[module][0];
        first + skid
    }

    /// Takes in every magnet's gap (m) and current (A) at `t`, and the
    /// `∫ v dt` (V·s) of the electrical step from `t`, in the magnets'
    /// order.
    pub fn observe_magnets(&mut self, t: f64, gap: &[f64], current: &[f64], volt_seconds: &[f64]) {
        let keep = t + 1e-12 >= self.next_history;
        if keep {
            self.next_history += HISTORY_STEP;
        }
        let extremes = &mut self.extremes;
        with_avx(
            #[inline(always)]
            || extremes.observe(gap, current, volt_seconds),
        );
        if !keep {
            return;
        }
        for p in &mut self.points {
            // The settling window ends at the run's end, at or after `t`,
            // and spans at most SETTLE_WINDOW: older samples are never read.
            while p
                .history
                .front()
                .is_some_and(|h| h.0 < t - SETTLE_WINDOW - HISTORY_STEP)
            {
                p.history.pop_front();
            }
            p.history.push_back((t, gap[p.sensor]));
        }
    }

    pub fn rail_contact(&mut self, point: usize) {
        self.points[point].rail_contacts += 1;
    }

    pub fn skid_contact(&mut self, point: usize, touching: bool) {
        let p = &mut self.points[point];
        if touching && !p.on_skid {
            p.skid_contacts += 1;
        }
        p.on_skid = touching;
    }

    /// The point starts resting on its skid (not counted as a landing).
    pub fn rest_on_skid(&mut self, point: usize) {
        self.points[point].on_skid = true;
    }

    pub fn diverged(&mut self, point: usize) {
        self.points[point].diverged = true;
    }

    pub fn finish(&self, time: f64, outcome: Outcome) -> Summary {
        let window = (0.2 * time).min(SETTLE_WINDOW);
        let points = self
            .points
            .iter()
            .map(|p| {
                let final_gap = p.history.back().map_or(f64::NAN, |h| h.1);
                let landed = p.on_skid || final_gap >= self.skid_gap - LANDED_MARGIN;
                let verdict = if p.diverged {
                    Verdict::Diverged
                } else if p.rail_contacts > 0 {
                    Verdict::RailStrike
                } else if landed {
                    Verdict::LandedOnSkids
                } else {
                    Verdict::Levitated
                };
                let extremes = p
                    .magnets
                    .clone()
                    .fold(Extremes::NONE, |a, g| a.merge(self.extremes.of(g, self.dt)));
                let tail: Vec<f64> = p
                    .history
                    .iter()
                    .filter(|h| h.0 >= time - window)
                    .map(|h| h.1)
                    .collect();
                let range = tail.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    - tail.iter().cloned().fold(f64::INFINITY, f64::min);
                PointSummary {
                    name: p.name.clone(),
                    module: p.module,
                    min_gap: extremes.min_gap,
                    max_gap: extremes.max_gap,
                    final_gap: Gap::from_m(final_gap),
                    max_current: extremes.max_current,
                    max_voltage: extremes.max_voltage,
                    skid_contacts: p.skid_contacts,
                    rail_contacts: p.rail_contacts,
                    settled: verdict == Verdict::Levitated
                        && tail.len() >= 5
                        && range <= SETTLE_BAND,
                    verdict,
                }
            })
            .collect();
        Summary {
            name: self.name.clone(),
            time: Time::from_s(time),
            duration: Time::from_s(self.duration),
            outcome,
            points,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use maglev_model::ModuleParams;

    /// A long run keeps a bounded history per point (the memory of the
    /// summary does not grow with time), and the settling test still sees
    /// the whole last window: a gap that moves only in the first second is
    /// settled at the end, one that moves in the last 0.1 s is not.
    #[test]
    fn the_history_is_bounded_and_keeps_the_settling_window() {
        let vehicle = Vehicle::train(&ModuleParams::cms3());
        let n = vehicle.magnet_count();
        let run = |moving: fn(f64) -> bool| {
            let dt = 1e-4;
            let mut b = SummaryBuilder::new("t", &vehicle, 20.0, dt);
            for k in 0..=200_000 {
                let t = k as f64 * dt;
                let gap = 8e-3
                    + if moving(t) {
                        1e-3 * (t * 100.0).sin()
                    } else {
                        0.0
                    };
                b.observe_magnets(t, &vec![gap; n], &vec![20.0; n], &vec![0.0; n]);
                assert!(b.points.iter().all(|p| p.history.len() <= HISTORY_LEN));
            }
            b.finish(20.0, Outcome::Completed)
        };
        assert!(run(|t| t < 1.0).points.iter().all(|p| p.settled));
        assert!(run(|t| t > 19.9).points.iter().all(|p| !p.settled));
    }
}
