//! The batched engine on one width's lanes (`super::width`): a worker's [`Batch`] of
//! [`LANES`] slots and its tick. Compiled once per width ([`crate::batch::x4`],
//! [`crate::batch::x8`]); the design is in [`crate::batch`].

use super::width::prelude::{SimdFloat, SimdMask};
use super::width::{F, LANES, M, Simd, is_set, lanes, mask, splat};
use super::{MetricsLanes, SampleLanes};
use mmauv_core::batch::{EnvCache, EnvLanes};
use mmauv_core::kinds::MAX_COUNTERS;
use mmauv_core::{
    Actuators, AnyLaw, AnyModel, AnyPath, DisturbanceTerm, Dynamics, Plant, PlantInput, Real,
    RefSample, SlotContact, Soa, State, rk4_in,
};

use crate::base::{Limits, TimeStamps, step_index};
use crate::batch::{Counts, Lane, LaneShape, Worker};
use crate::record::RunRecord;
use crate::sim::StopStats;

/// [`TimeStamps::stamp`] of every lane, bit for bit: `round` as the scalar stamp computes it
/// (`trunc` for its integer part, which differs from `as i64 as f64` only in the sign of a
/// zero, and the result takes `n`'s sign), and the same division.
#[inline(always)]
fn stamp_lanes<S: Simd>(stamps: &TimeStamps, t: F<S>) -> F<S> {
    match stamps.scale() {
        Some(scale) => {
            let n = t * scale;
            let whole = n.trunc();
            let frac = n - whole;
            let rounded = F::select(
                frac.ge(frac.c(0.5)),
                whole + 1.0,
                F::select(frac.le(frac.c(-0.5)), whole - 1.0, whole),
            );
            F::select(
                Real::abs(n).lt(n.c(9.0e15)),
                rounded.copysign(n) / scale,
                t,
            )
        }
        None => t,
    }
}

/// The vectors of the runs in the slots (a copy of a live lane in an empty slot).
///
/// While they live, the lanes' states, current reference samples and metrics are the runs'
/// own: each run's are loaded into them when the slots are filled and stored back before the
/// slots change ([`Vectors::store`]).
struct Vectors<S: Simd> {
    plant: AnyModel<F<S>>,
    controller: AnyLaw<F<S>>,
    env: EnvLanes<F<S>>,
    limits: Limits<F<S>>,
    /// Each lane's slot length, for its limits.
    slot_length: F<S>,
    actuators: Actuators<F<S>>,
    slot: SlotLanes<S>,
    metrics: MetricsLanes<S>,
    /// The lanes' reference, when every lane's has the same closed form (else sampled lane by
    /// lane).
    reference: Option<AnyPath<F<S>>>,
    state: State<F<S>>,
    /// The reference samples of the current control sample.
    current: RefSample<F<S>>,
    /// Each lane's step index `k * substeps + sub`, as [`step_index`] gives it.
    steps: F<S>,
    /// The lanes whose mass rests at the upper and at the lower end (a bit per lane).
    resting: [u64; 2],
}

impl<S: Simd> Vectors<S> {
    /// Each run's metrics, state, reference sample and what its controller keeps from the
    /// lanes back into its own.
    fn store(&self, slots: &mut [Option<Lane<'_>>; LANES]) {
        for (j, slot) in slots.iter_mut().enumerate() {
            if let Some(lane) = slot {
                self.metrics.store(j, &mut lane.recorders.0);
                lane.state = State::lane(&self.state, j);
                lane.current = RefSample::lane(&self.current, j);
                lane.controller.set_law(&AnyLaw::lane(&self.controller, j));
            }
        }
    }
}

/// A bit per slot that holds a run for which `f` is true.
fn slot_bits(slots: &[Option<Lane<'_>>; LANES], f: impl Fn(&Lane<'_>) -> bool) -> u64 {
    (0..LANES)
        .filter(|&j| slots[j].as_ref().is_some_and(&f))
        .map(|j| 1 << j)
        .sum()
}

/// The slots whose mass rests at the upper and at the lower end of the slot, a bit per slot.
fn resting_bits(slots: &[Option<Lane<'_>>; LANES]) -> [u64; 2] {
    [SlotContact::Upper, SlotContact::Lower].map(|c| slot_bits(slots, |l| l.contact == c))
}

/// The ends of the lanes' slots, for the steps that meet none.
#[derive(Clone, Copy, Debug)]
struct SlotLanes<S: Simd> {
    /// The lanes whose plant has end stops.
    stops: M<S>,
    /// `l/2` and `-l/2`.
    upper: F<S>,
    lower: F<S>,
}

impl<S: Simd> SlotLanes<S> {
    fn new(simd: S, plants: [&Plant<AnyModel>; LANES]) -> Self {
        let half = plants.map(|p| p.dynamics.half_slot());
        SlotLanes {
            stops: mask(simd, plants.map(|p| p.end_stops.is_some())),
            upper: lanes(simd, half),
            lower: lanes(simd, half.map(|h| -h)),
        }
    }

    /// The lanes whose step ends at `next` itself in [`Plant::step_from`]: without end stops,
    /// or free (`resting` clear) and not carried past an end (its `crossing` is `None`).
    #[inline(always)]
    fn unhindered(&self, next: &State<F<S>>, resting: M<S>) -> M<S> {
        let crossing = next.s.gt(self.upper) | next.s.lt(self.lower);
        !self.stops | !(resting | crossing)
    }
}

/// [`LANES`] slots, each empty or holding a run, computed in instruction set `S`.
pub struct Batch<'t, S: Simd> {
    simd: S,
    slots: [Option<Lane<'t>>; LANES],
    /// The vectors of the slots' runs; `None` after a slot changed.
    vectors: Option<Box<Vectors<S>>>,
    /// The lanes' disturbance at the last stage of the last step.
    last: EnvCache<F<S>>,
    /// A slot emptied during the current tick.
    changed: bool,
}

impl<'t, S: Simd> Batch<'t, S> {
    /// Empty slots.
    pub fn new(simd: S) -> Self {
        Batch {
            simd,
            slots: Default::default(),
            vectors: None,
            last: EnvCache::new(simd),
            changed: false,
        }
    }

    /// True when no slot holds a run.
    pub fn is_empty(&self) -> bool {
        self.slots.iter().all(Option::is_none)
    }

    /// True when a slot is free.
    pub fn has_room(&self) -> bool {
        self.slots.iter().any(Option::is_none)
    }

    /// The shape of the runs in the slots (`None` when empty): only runs of this shape join.
    pub fn shape(&self) -> Option<&LaneShape> {
        self.slots.iter().flatten().next().map(|l| &l.shape)
    }

    /// Puts `lane` into a free slot; gives it back when the batch is full or holds runs of
    /// another shape ([`LaneShape`]).
    pub fn insert(&mut self, lane: Lane<'t>) -> Result<(), Box<Lane<'t>>> {
        if self.shape().is_some_and(|s| *s != lane.shape) {
            return Err(Box::new(lane));
        }
        let Some(free) = self.slots.iter().position(Option::is_none) else {
            return Err(Box::new(lane));
        };
        // The lanes' records go back to their runs before the slot is filled (the vectors'
        // lane of an empty slot holds a copy of another run's).
        self.release();
        self.slots[free] = Some(lane);
        Ok(())
    }

    /// Drops the vectors, what the runs keep in them stored back first.
    fn release(&mut self) {
        if let Some(vectors) = self.vectors.take() {
            vectors.store(&mut self.slots);
        }
    }

    /// The vectors of the current slots (rebuilt when a slot changed).
    fn vectors(&mut self) -> Box<Vectors<S>> {
        let simd = self.simd;
        if self.vectors.is_none() {
            self.last = EnvCache::new(simd);
            let lanes = self.live_lanes();
            let terms: [[&[DisturbanceTerm]; 3]; LANES] =
                lanes.map(|l| [&l.terms[0][..], &l.terms[1][..], &l.terms[2][..]]);
            let plants = lanes.map(|l| &l.plant);
            let laws = lanes.map(|l| l.controller.law());
            let path = lanes[0].path.filter(|p| {
                lanes
                    .iter()
                    .all(|l| l.path.is_some_and(|q| q.shape() == p.shape()))
            });
            let vectors = Vectors {
                plant: AnyModel::gather::<F<S>>(simd, |j| lanes[j].plant.dynamics),
                controller: AnyLaw::gather::<F<S>>(simd, |j| laws[j]),
                env: EnvLanes::new(simd, |j| terms[j]).expect("lanes of the same shape"),
                limits: Limits::gather::<F<S>>(simd, |j| lanes[j].limits),
                slot_length: super::width::lanes(simd, lanes.map(|l| l.slot_length)),
                actuators: Actuators::gather::<F<S>>(simd, |j| plants[j].actuators()),
                slot: SlotLanes::new(simd, plants),
                metrics: MetricsLanes::new(simd, lanes.map(|l| &l.recorders.0)),
                reference: path.map(|_| {
                    AnyPath::gather::<F<S>>(simd, |j| lanes[j].path.expect("a closed form"))
                }),
                state: State::gather::<F<S>>(simd, |j| lanes[j].state),
                current: RefSample::gather::<F<S>>(simd, |j| lanes[j].current),
                steps: super::width::lanes(simd, lanes.map(|l| step_index(l.k * l.substeps))),
                resting: resting_bits(&self.slots),
            };
            self.vectors = Some(Box::new(vectors));
        }
        self.vectors.take().expect("just built")
    }

    /// One control sample of every run in the slots: record it, and advance one control period.
    /// Runs that end are handed to `done`.
    pub fn tick(&mut self, done: &mut dyn FnMut(RunRecord)) {
        if self.is_empty() {
            return;
        }
        let mut vectors = self.vectors();
        // The tick compiled for `S` (everything it calls on vectors is inlined into it).
        self.simd.vectorize(
            #[inline(always)]
            || self.tick_with(&mut vectors, done),
        );
        self.vectors = Some(vectors);
        if self.changed {
            self.release();
        }
    }

    #[inline(always)]
    fn tick_with(&mut self, vectors: &mut Vectors<S>, done: &mut dyn FnMut(RunRecord)) {
        let simd = self.simd;
        let Vectors {
            plant,
            controller,
            env,
            limits,
            slot_length,
            actuators,
            slot,
            metrics,
            reference,
            state,
            current,
            steps,
            resting,
        } = vectors;
        self.changed = false;
        let live = self.slots.iter().flatten().next().expect("a live lane");
        let (substeps, h, stamps) = (live.substeps, splat(simd, live.h), live.stamps);
        let stamps = stamp_lanes(&stamps, *steps * h);
        let trig = state.theta.sin_cos();
        let cmd = controller.command(*steps * h, state, current, trig);
        let input = actuators.apply(cmd.thrust, cmd.w1c);
        let error = [state.x - current.q[0], state.y - current.q[1]];
        metrics.record(&SampleLanes {
            t: stamps,
            error,
            e_q: state.body_error_with(trig, current.q),
            s: state.s,
            w1: state.w1,
            thrust: cmd.thrust,
            applied_thrust: input.thrust,
            w1c: cmd.w1c,
            applied_w1c: input.w1c,
            demand: cmd.demand,
            s_c: cmd.s_c,
        });
        let stamps = <[f64; LANES]>::from(stamps);
        let error = error.map(<[f64; LANES]>::from);
        let counted: [u64; MAX_COUNTERS] = cmd.counted.map(|m| m.to_bitmask());
        for (j, slot) in self.slots.iter_mut().enumerate() {
            let Some(lane) = slot else { continue };
            lane.controller.count(counted.map(|bits| (bits >> j) & 1 == 1));
            lane.record(stamps[j], || [error[0][j], error[1][j]]);
            if lane.k >= lane.periods {
                metrics.store(j, &mut lane.recorders.0);
                done(slot.take().expect("a lane").finish());
                self.changed = true;
            }
        }
        if self.is_empty() {
            return;
        }
        let mut period = [StopStats::default(); LANES];
        // The lanes whose run goes on (not ended, not diverged).
        let mut running = slot_bits(&self.slots, |_| true);
        for sub in 0..substeps {
            let [upper, lower] = resting.map(|bits| M::from_bitmask(simd, bits));
            // The first step starts from the states the controller saw (and their trig).
            let trig = (sub == 0).then_some(trig);
            let last = &mut self.last;
            let next = rk4_in(
                plant,
                state,
                match trig {
                    Some(trig) => trig,
                    None => state.theta.sin_cos(),
                },
                &input,
                #[inline(always)]
                |t| env.sample_cached(t, last),
                [upper, lower],
                *steps * h,
                h,
            );
            let admitted = limits.admits(&next, *slot_length);
            // Most steps meet no end of the slot and stay within the limits: they end at
            // `next`, in lanes. The others take the rest of `Plant::step` lane by lane.
            let ends_at_next = admitted & slot.unhindered(&next, upper | lower);
            let by_lane = running & !ends_at_next.to_bitmask();
            if by_lane == 0 {
                *state = select_state(ends_at_next, &next, state);
            } else {
                self.step_by_lane(
                    (by_lane, ends_at_next),
                    (&next, admitted),
                    &input,
                    sub,
                    &mut period,
                    &mut running,
                    state,
                );
                *resting = resting_bits(&self.slots);
            }
            *steps += 1.0;
        }
        for (j, slot) in self.slots.iter_mut().enumerate() {
            let Some(lane) = slot else { continue };
            lane.stops.contacts += period[j].contacts;
            lane.stops.time_at_stop += period[j].time_at_stop;
            if running & (1 << j) == 0 {
                metrics.store(j, &mut lane.recorders.0);
                done(slot.take().expect("a lane").finish());
                self.changed = true;
                continue;
            }
            lane.k += 1;
            if reference.is_none() {
                lane.current = lane.reference.sample(lane.time());
            }
        }
        if !self.is_empty() {
            *current = match reference {
                Some(reference) => reference.sample_in(*steps * h),
                None => RefSample::gather::<F<S>>(simd, |j| *self.references()[j]),
            };
        }
    }

    /// The RK4 step from `state` to `next` (`admitted`: [`Limits::admits`] of `next`) taken in
    /// the lanes of `ends_at_next`, and the rest of [`Plant::step`] for the runs in `by_lane`
    /// (a bit per lane) in each lane's scalar code ([`Lane::after_step`]), their states put
    /// back into `state`; the lanes that diverged cleared from `running`.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)] // the step's context, lanes and lane by lane
    fn step_by_lane(
        &mut self,
        (by_lane, ends_at_next): (u64, M<S>),
        (next, admitted): (&State<F<S>>, M<S>),
        input: &PlantInput<F<S>>,
        sub: usize,
        period: &mut [StopStats; LANES],
        running: &mut u64,
        state: &mut State<F<S>>,
    ) {
        let before: [State; LANES] = std::array::from_fn(|j| State::lane(state, j));
        let chosen = select_state(ends_at_next, next, state);
        let mut states: [State; LANES] = std::array::from_fn(|j| State::lane(&chosen, j));
        let next: [State; LANES] = std::array::from_fn(|j| State::lane(next, j));
        let [thrust, w1c] = [input.thrust, input.w1c].map(<[f64; LANES]>::from);
        for (j, slot) in self.slots.iter_mut().enumerate() {
            let Some(lane) = slot.as_mut().filter(|_| by_lane & (1 << j) != 0) else {
                continue;
            };
            lane.state = before[j];
            let input = PlantInput {
                thrust: thrust[j],
                w1c: w1c[j],
            };
            let step = lane.k * lane.substeps + sub;
            if !lane.after_step(next[j], is_set(admitted, j), &input, step, &mut period[j]) {
                *running &= !(1 << j);
            }
            states[j] = lane.state;
        }
        *state = State::gather::<F<S>>(self.simd, |j| states[j]);
    }

    /// The lanes in the slots (a live one in an empty slot); at least one slot holds a run.
    #[inline(always)]
    fn live_lanes(&self) -> [&Lane<'t>; LANES] {
        let live = self.slots.iter().flatten().next().expect("a live lane");
        std::array::from_fn(|j| self.slots[j].as_ref().unwrap_or(live))
    }

    /// The references in the slots (a live lane's in an empty one).
    #[inline(always)]
    fn references(&self) -> [&RefSample; LANES] {
        self.live_lanes().map(|l| &l.current)
    }
}

/// Per lane: `a`'s state where `mask` is set, `b`'s elsewhere.
#[inline(always)]
fn select_state<S: Simd>(mask: M<S>, a: &State<F<S>>, b: &State<F<S>>) -> State<F<S>> {
    let (a, b) = (a.to_array(), b.to_array());
    State::from_array(std::array::from_fn(|i| F::select(mask, a[i], b[i])))
}

/// Batches a worker keeps at once, one per shape of its runs ([`LaneShape`]): a campaign that
/// varies a law's mode (or its disturbance's kinds) fills one batch per mode.
const BATCHES: usize = 4;

/// [`crate::batch::work`] in instruction set `S`, on this width's lanes.
pub fn work<S: Simd>(simd: S, worker: Worker<'_>) -> Counts {
    let Worker {
        timing,
        times,
        next,
        prepare,
        scalar,
        done,
    } = worker;
    let mut counts = Counts::default();
    let mut batches: Vec<Batch<'_, S>> = Vec::new();
    // A run whose shape's batch is full: it waits for the next tick.
    let mut waiting: Option<Lane<'_>> = None;
    let mut queue_open = true;
    loop {
        loop {
            // A waiting run whose batch is still full waits on, where it is (a run is large: it
            // moves only into its slot).
            if let Some(lane) = &waiting
                && batches
                    .iter()
                    .any(|b| b.shape() == Some(&lane.shape) && !b.has_room())
            {
                break;
            }
            // The run, with its scenario when it was just prepared (for the fallback below).
            let (lane, scenario) = match waiting.take() {
                Some(lane) => (lane, None),
                None => {
                    if !queue_open {
                        break;
                    }
                    let Some(i) = next() else {
                        queue_open = false;
                        break;
                    };
                    let (values, scenario) = prepare(i);
                    let lane = match &scenario {
                        Ok(s) => Lane::new(i, values, s, timing, times),
                        Err(_) => Err((values, "a scenario that does not load".into())),
                    };
                    match lane {
                        Ok(lane) => (lane, Some(scenario)),
                        Err((values, why)) => {
                            counts.fell_back(why);
                            done(scalar(i, values, scenario));
                            continue;
                        }
                    }
                }
            };
            // Its shape's batch, else an empty one, else a new one.
            let same = batches.iter().position(|b| b.shape() == Some(&lane.shape));
            let target = same
                .or_else(|| batches.iter().position(Batch::is_empty))
                .or_else(|| {
                    (batches.len() < BATCHES).then(|| {
                        batches.push(Batch::new(simd));
                        batches.len() - 1
                    })
                });
            let Some(target) = target else {
                counts.fell_back(format!("a shape of run beside {BATCHES} others at once (plant, law and mode)"));
                let Lane { i, values, .. } = lane;
                done(scalar(i, values, scenario.unwrap_or_else(|| prepare(i).1)));
                continue;
            };
            match batches[target].insert(lane) {
                Ok(()) => counts.lanes += 1,
                Err(lane) => {
                    // Its batch is full.
                    waiting = Some(*lane);
                    break;
                }
            }
        }
        if batches.iter().all(Batch::is_empty) {
            return counts;
        }
        for batch in &mut batches {
            batch.tick(done);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::{Timing, on_every_isa};
    use mmauv_core::State;

    /// A run put into a batch whose other runs are under way (its vectors built, with a copy
    /// of a run in the empty slot) records its own metrics: the same as the same run's from
    /// the start of the batch.
    #[test]
    fn a_run_put_into_a_running_batch_has_its_own_record() {
        on_every_isa!(check_insert);
    }

    fn check_insert<S: Simd>(simd: S) {
        let set = ["simulation.duration=12".parse().unwrap()];
        let s = crate::scenario::load("paper-robustness", &set)
            .unwrap()
            .scenario;
        let times = crate::campaign::stats::envelope_times(s.simulation.duration);
        let lane = |i| {
            Lane::new(i, Vec::new(), &s, Timing::of(&s), &times)
                .unwrap_or_else(|_| panic!("run {i} not in lanes"))
        };
        let mut batch = Batch::new(simd);
        let mut records = Vec::new();
        assert!(batch.insert(lane(0)).is_ok());
        for _ in 0..30 {
            batch.tick(&mut |r| records.push(r));
        }
        assert!(batch.insert(lane(1)).is_ok());
        while !batch.is_empty() {
            batch.tick(&mut |r| records.push(r));
        }
        let [first, second] = &records[..] else {
            panic!("{} records", records.len());
        };
        assert_eq!((first.i, second.i), (0, 1));
        let bits = |r: &RunRecord| {
            r.metrics
                .iter()
                .map(|m| m.map(f64::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(second), bits(first));
        assert_eq!(second.metric("samples"), Some(121.0));
    }

    /// The lanes' actuators apply what each lane's plant applies (`Plant::apply`), bit for bit,
    /// for commands at, beyond and between the limits, signed zeros, infinities and NaN.
    #[test]
    fn the_lanes_apply_what_each_plant_applies() {
        on_every_isa!(check_apply);
    }

    fn check_apply<S: Simd>(simd: S) {
        let plant = |f_min, f_max, w1_max| Plant {
            dynamics: AnyModel::Paper(mmauv_core::PaperModel::new(mmauv_core::Model::new(
                mmauv_core::ModelParams::default(),
            ))),
            thruster: mmauv_core::ThrusterLimits { f_min, f_max },
            w1_max,
            end_stops: None,
        };
        let plants: [_; LANES] = {
            let four = [
                plant(0.0, 500.0, f64::INFINITY),
                plant(-10.0, 10.0, 3.0),
                plant(5.0, 5.0, 0.0),
                plant(0.0, 250.0, 1e-3),
            ];
            std::array::from_fn(|j| four[j % 4])
        };
        let actuators = Actuators::gather::<F<S>>(simd, |j| plants[j].actuators());
        let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 1e300];
        for v in [500.0_f64, 10.0, 3.0, 5.0, 1e-3, 250.0] {
            values.extend([v, -v, v.next_up(), v.next_down(), -v.next_up(), 0.5 * v]);
        }
        for (i, &thrust) in values.iter().enumerate() {
            // Each lane's commands differ: the values shifted by lane.
            let pick = |j: usize| values[(i + 3 * j) % values.len()];
            let thrust = lanes(
                simd,
                std::array::from_fn(|j| if j == 0 { thrust } else { pick(j) }),
            );
            let w1c = lanes(simd, std::array::from_fn(|j| pick(j + 1)));
            let got = actuators.apply(thrust, w1c);
            let [thrust, w1c] = [thrust, w1c].map(<[f64; LANES]>::from);
            let [got_thrust, got_w1c] = [got.thrust, got.w1c].map(<[f64; LANES]>::from);
            for (j, p) in plants.iter().enumerate() {
                let want = p.apply(&mmauv_core::Command {
                    thrust: thrust[j],
                    w1c: w1c[j],
                    offset: None,
                });
                assert_eq!(
                    [got_thrust[j], got_w1c[j]].map(f64::to_bits),
                    [want.thrust, want.w1c].map(f64::to_bits),
                    "lane {j}: thrust {:e}, w1c {:e}",
                    thrust[j],
                    w1c[j]
                );
            }
        }
    }

    /// A step the lanes take as it is (`SlotLanes::unhindered`) is one that `Plant::step_from`
    /// leaves as it is: the same state, contact and no report. And every step of a plant without
    /// end stops, or of a free mass that reaches no end of the slot, is one.
    #[test]
    fn the_steps_the_lanes_keep_are_those_step_from_keeps() {
        on_every_isa!(check_unhindered);
    }

    fn check_unhindered<S: Simd>(simd: S) {
        let s = crate::scenario::load("paper-robustness", &[])
            .unwrap()
            .scenario;
        let times = crate::campaign::stats::envelope_times(s.simulation.duration);
        let Ok(lane) = Lane::new(0, Vec::new(), &s, Timing::of(&s), &times) else {
            panic!("paper-robustness not in lanes");
        };
        let with = |end_stops| Plant {
            end_stops,
            ..lane.plant
        };
        let stops = |restitution| Some(mmauv_core::EndStops { restitution });
        let plants: [_; LANES] = {
            let four = [
                with(stops(0.5)),
                with(None),
                with(stops(0.0)),
                with(stops(1.0)),
            ];
            std::array::from_fn(|j| four[j % 4])
        };
        let slot = SlotLanes::new(simd, plants.each_ref());
        let half = lane.plant.dynamics.half_slot();
        let values = [
            0.0,
            -0.0,
            0.3 * half,
            half,
            -half,
            half.next_down(),
            half.next_up(),
            (-half).next_down(),
            2.0 * half,
            -5.0 * half,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let start = State {
            s: 0.5 * half,
            s_dot: 0.01,
            ..State::default()
        };
        let input = PlantInput {
            thrust: 100.0,
            w1c: 0.5,
        };
        let mut kept = 0;
        for contact in [SlotContact::Free, SlotContact::Upper, SlotContact::Lower] {
            for i in 0..values.len() {
                let next: [State; LANES] = std::array::from_fn(|j| State {
                    s: values[(i + j) % values.len()],
                    s_dot: 0.02,
                    ..start
                });
                let resting = mask(simd, [contact != SlotContact::Free; LANES]);
                let got = slot.unhindered(&State::gather::<F<S>>(simd, |j| next[j]), resting);
                for (j, p) in plants.iter().enumerate() {
                    let reaches_no_end = !(next[j].s > half || next[j].s < -half);
                    let expected =
                        p.end_stops.is_none() || (contact == SlotContact::Free && reaches_no_end);
                    assert_eq!(
                        is_set(got, j),
                        expected,
                        "lane {j}, {contact:?}, s = {:e}",
                        next[j].s
                    );
                    if expected {
                        kept += 1;
                        let (mut st, mut c) = (start, contact);
                        let report =
                            p.step_from(&mut st, &mut c, &input, &lane.env, 0.0, 0.1, next[j]);
                        assert_eq!(
                            st.to_array().map(f64::to_bits),
                            next[j].to_array().map(f64::to_bits)
                        );
                        assert_eq!((c, report), (contact, mmauv_core::StepReport::default()));
                    }
                }
            }
        }
        assert!(kept > 40, "{kept} steps kept");
    }

    /// The lanes' divergence check is `Limits::admits`, lane by lane, in every instruction set:
    /// at the limits, just beyond them, and for NaN and infinities in each state.
    #[test]
    fn the_lanes_admit_exactly_the_states_limits_admit() {
        on_every_isa!(check);
    }

    fn check<S: Simd>(simd: S) {
        let tight = Limits {
            position: 10.0,
            speed: 1.0,
            pitch_rate: 0.5,
            slot_lengths: 2.0,
            slot_speed: 0.3,
            force: 4.0,
        };
        let of: [_; LANES] = {
            let four = [
                (Limits::default(), 0.2),
                (tight, 0.2),
                (tight, 0.3),
                (
                    Limits {
                        force: f64::INFINITY,
                        ..tight
                    },
                    0.1,
                ),
            ];
            std::array::from_fn(|j| four[j % 4])
        };
        let limits = Limits::gather::<F<S>>(simd, |j| of[j].0);
        let slot_length = lanes(simd, of.map(|(_, slot)| slot));
        let base = State {
            x: 1.0,
            y: -2.0,
            theta: 0.3,
            u: 0.5,
            v: -0.1,
            r: 0.05,
            s: 0.01,
            s_dot: 0.02,
            w1: 1.5,
        };
        let mut states = vec![base];
        let specials = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0];
        for i in 0..State::LEN {
            for v in specials
                .into_iter()
                .chain([10.0, 1.0, 0.5, 0.4, 0.6, 0.3, 4.0, 1e6, 1e7])
            {
                for x in [v, -v, v.next_up(), v.next_down()] {
                    let mut a = base.to_array();
                    a[i] = x;
                    states.push(State::from_array(a));
                }
            }
        }
        for chunk in states.chunks(LANES) {
            let four: [State; LANES] = std::array::from_fn(|j| chunk[j % chunk.len()]);
            let got = limits.admits(&State::gather::<F<S>>(simd, |j| four[j]), slot_length);
            for j in 0..LANES {
                let (l, slot) = of[j];
                assert_eq!(
                    is_set(got, j),
                    l.admits(&four[j], slot),
                    "{:?} in lane {j}",
                    four[j]
                );
            }
        }
    }

    /// The stamps of the lanes are `stamp`'s, bit for bit, in every instruction set: sample
    /// times, halves of the scale, signed zeros, NaN, infinities and times past the limit.
    #[test]
    fn stamps_in_lanes_are_the_scalar_stamps() {
        crate::batch::on_every_isa!(check_stamps);
    }

    fn check_stamps<S: Simd>(simd: S) {
        let mut ts = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            9.0e14,
            1e300,
        ];
        for k in -3000..30_000_i32 {
            ts.push(crate::sim::step_time(k.unsigned_abs() as usize, 0.1) * f64::from(k.signum()));
            let half = (f64::from(k) + 0.5) / 40.0;
            ts.extend([half, half.next_up(), half.next_down(), -half]);
        }
        for t in [9.0e15_f64, 9.0e14, 9.0e13, 9.0e12, 4.5e12 + 0.5] {
            ts.extend([t, t.next_up(), t.next_down(), -t]);
        }
        for h in [0.1, 0.05, 1.0 / 3.0, 0.025] {
            let stamps = TimeStamps::new(h);
            for chunk in ts.chunks(LANES) {
                let t: [f64; LANES] = std::array::from_fn(|j| chunk[j % chunk.len()]);
                let got = <[f64; LANES]>::from(stamp_lanes(&stamps, lanes(simd, t)));
                for j in 0..LANES {
                    let want = stamps.stamp(t[j]);
                    assert_eq!(got[j].to_bits(), want.to_bits(), "h {h}, t {:e}", t[j]);
                }
            }
        }
    }
}
