//! The solver's stream: the solver thread publishes what it computes, and every consumer
//! (window, offscreen frames, recordings, data writers, the progress bar) subscribes to it
//! through one small interface, [`Consumer`].
//!
//! Two ways to subscribe, so that a slow consumer never changes the solver's results and
//! never holds it up without bound:
//! - [`Delivery::Every`]: every message, through a bounded queue. When the queue is full the
//!   solver waits for the consumer (back-pressure: memory stays bounded, nothing is lost).
//! - [`Delivery::Latest`]: the newest frame only (a mailbox the solver overwrites); the
//!   solver never waits. For displays.

use crate::pipeline::TimingReport;
use crate::scenario::{PressureProbe, Probe};
use crate::solver::{BodyState, Kind, Params, StepStats};
use crate::space::Vector;
use glam::DVec2;
use serde::Serialize;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

/// One probe's reading: the solid concentration of eq. (22) at a fixed point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeSample {
    pub name: String,
    pub x: f64,
    pub y: f64,
    pub concentration: f64,
}

/// One step's wall pressure probe readings ([`crate::scenario::PressureProbe`]): the mean
/// pressure (Pa) of the wall particles within each sensor's radius after the step, in the
/// probes' order of the run header.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PressureSample {
    /// Time at the end of the step.
    pub time: f64,
    pub step: u64,
    pub pressure: Vec<f64>,
}

/// A snapshot of the particles at one output time, in 2-D (`Frame`) or 3-D
/// (`Frame<DVec3>`).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame<V: Vector = DVec2> {
    pub time: f64,
    pub step: u64,
    pub pos: Vec<V>,
    pub vel: Vec<V>,
    pub pressure: Vec<f64>,
    pub kind: Vec<Kind>,
    pub free_surface: Vec<bool>,
    pub number_density: Vec<f64>,
    pub concentration: Vec<f64>,
    /// Each particle's index into the run header's `params.bodies`, or
    /// [`crate::solver::NO_BODY`]. Not a field of the particle schema: it is not a
    /// physical quantity, and the particle CSVs (which a replay reads back) stay as they
    /// were. Empty in a frame read back from those CSVs ([`Frame::body_of`] reads it so).
    pub body: Vec<u32>,
    /// The state of each of the header's `params.bodies` at the frame's time, in order
    /// (empty where the scenario has none, or in a frame read back from particle CSVs).
    pub bodies: Vec<BodyState<V>>,
    pub probes: Vec<ProbeSample>,
    /// Each particle's grain class ([`crate::solver::Particles::grain_class`]): empty where
    /// the run has one (or a frame read back from particle CSVs); not a field of the
    /// particle schema, for the reason `body` is not.
    pub grain_class: Vec<u8>,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Outcome {
    /// Reached the end time.
    Completed,
    /// Stopped on request (Ctrl-C, a window closed, a consumer failed).
    Stopped { reason: String },
    /// The solver failed: a blow-up or a solver that did not converge.
    Failed { step: u64, time: f64, error: String },
}

/// The last message of a run.
#[derive(Clone, Debug)]
pub struct RunEnd<V: Vector = DVec2> {
    pub outcome: Outcome,
    pub steps: u64,
    pub time: f64,
    pub wall_seconds: f64,
    pub timings: TimingReport,
    /// The state before the failing step, for a failed run.
    pub last_good: Option<Arc<Frame<V>>>,
}

/// The first message of a run: what every consumer needs before the first frame, so that
/// none of them reads it out of the scenario.
#[derive(Clone, Debug)]
pub struct RunHeader<V = DVec2> {
    /// The scenario's name.
    pub scenario: String,
    /// The model's parameters (d0, densities, radii, schemes).
    pub params: Params<V>,
    /// The tank's inner width and height (and breadth, in 3-D) (m); the pairs of eddies
    /// are sought about its centre line.
    pub tank: V,
    /// Simulated time between frames (s); frames fall at `time_origin` + k · interval.
    pub frame_interval: f64,
    pub time_origin: f64,
    /// The run's start (a resumed run starts later than its origin) and end (s).
    pub start_time: f64,
    pub end_time: f64,
    /// Particles of each phase at the start.
    pub liquid: usize,
    pub solid: usize,
    pub wall: usize,
    /// The probes at the start (the window may add more later).
    pub probes: Vec<Probe>,
    /// The wall pressure probes, read every step ([`Message::Pressures`]).
    pub pressure_probes: Vec<PressureProbe>,
}

impl<V> RunHeader<V> {
    /// The particle spacing d0 (m).
    pub fn d0(&self) -> f64 {
        self.params.d0
    }
}

#[derive(Debug)]
pub enum Message<V: Vector = DVec2> {
    Start(Arc<RunHeader<V>>),
    Step(StepStats),
    /// After each step where the scenario has pressure probes.
    Pressures(Arc<PressureSample>),
    Frame(Arc<Frame<V>>),
    End(Arc<RunEnd<V>>),
}

// Clone whatever V is: the messages hold their data behind `Arc`s.
impl<V: Vector> Clone for Message<V> {
    fn clone(&self) -> Self {
        match self {
            Message::Start(h) => Message::Start(h.clone()),
            Message::Step(s) => Message::Step(*s),
            Message::Pressures(p) => Message::Pressures(p.clone()),
            Message::Frame(f) => Message::Frame(f.clone()),
            Message::End(e) => Message::End(e.clone()),
        }
    }
}

/// A consumer of the solver's stream. Each runs on a thread of its own, so a slow one
/// holds up neither the solver (beyond its bounded queue) nor the other consumers.
pub trait Consumer<V: Vector = DVec2>: Send {
    /// The run header, before anything else.
    fn on_start(&mut self, _header: &RunHeader<V>) -> anyhow::Result<()> {
        Ok(())
    }
    fn on_step(&mut self, _stats: &StepStats) -> anyhow::Result<()> {
        Ok(())
    }
    /// The wall pressure probes' readings after a step (only where there are probes).
    fn on_pressures(&mut self, _sample: &PressureSample) -> anyhow::Result<()> {
        Ok(())
    }
    fn on_frame(&mut self, frame: &Frame<V>) -> anyhow::Result<()>;
    fn on_end(&mut self, _end: &RunEnd<V>) -> anyhow::Result<()> {
        Ok(())
    }
}

#[derive(Clone, Copy, Debug)]
pub enum Delivery {
    /// Every message, through a queue of this many messages.
    Every { capacity: usize },
    /// The newest frame only, and the end.
    Latest,
}

/// The mailbox of a [`Delivery::Latest`] subscriber.
pub struct Mailbox<V: Vector = DVec2> {
    slot: Mutex<MailboxSlot<V>>,
    ready: Condvar,
}

impl<V: Vector> Default for Mailbox<V> {
    fn default() -> Self {
        Self {
            slot: Mutex::new(MailboxSlot {
                header: None,
                header_taken: false,
                frame: None,
                end: None,
                closed: false,
            }),
            ready: Condvar::new(),
        }
    }
}

struct MailboxSlot<V: Vector> {
    header: Option<Arc<RunHeader<V>>>,
    header_taken: bool,
    frame: Option<Arc<Frame<V>>>,
    end: Option<Arc<RunEnd<V>>>,
    closed: bool,
}

impl<V: Vector> Mailbox<V> {
    /// The newest frame, if one arrived since the last call, without waiting.
    pub fn take_frame(&self) -> Option<Arc<Frame<V>>> {
        self.slot.lock().unwrap().frame.take()
    }

    /// The run header, once the run has started.
    pub fn header(&self) -> Option<Arc<RunHeader<V>>> {
        self.slot.lock().unwrap().header.clone()
    }

    /// The end of the run, once it has come.
    pub fn end(&self) -> Option<Arc<RunEnd<V>>> {
        self.slot.lock().unwrap().end.clone()
    }

    /// Waits for the next frame or the end. `None` when the run ended and the last frame was taken.
    fn wait(&self) -> Option<Message<V>> {
        let mut slot = self.slot.lock().unwrap();
        loop {
            if let (Some(h), false) = (slot.header.clone(), slot.header_taken) {
                slot.header_taken = true;
                return Some(Message::Start(h));
            }
            if let Some(f) = slot.frame.take() {
                return Some(Message::Frame(f));
            }
            if let Some(e) = slot.end.clone() {
                if !slot.closed {
                    slot.closed = true;
                    return Some(Message::End(e));
                }
                return None;
            }
            slot = self.ready.wait(slot).unwrap();
        }
    }

    fn put(&self, msg: &Message<V>) {
        let mut slot = self.slot.lock().unwrap();
        match msg {
            Message::Start(h) => slot.header = Some(h.clone()),
            Message::Frame(f) => slot.frame = Some(f.clone()),
            Message::End(e) => slot.end = Some(e.clone()),
            Message::Step(_) | Message::Pressures(_) => return,
        }
        self.ready.notify_all();
    }
}

enum Subscriber<V: Vector> {
    Every {
        name: String,
        tx: SyncSender<Message<V>>,
    },
    Latest(Arc<Mailbox<V>>),
}

/// The solver's side of the stream: fans each message out to every subscriber.
pub struct Broadcaster<V: Vector = DVec2> {
    subscribers: Vec<Subscriber<V>>,
    /// Names of `Every` consumers that went away before the end (they failed).
    lost: Vec<String>,
}

impl<V: Vector> Default for Broadcaster<V> {
    fn default() -> Self {
        Self {
            subscribers: Vec::new(),
            lost: Vec::new(),
        }
    }
}

impl<V: Vector> Broadcaster<V> {
    pub fn new() -> Self {
        Self::default()
    }

    /// Subscribes a mailbox that always holds the newest frame (for a window).
    pub fn subscribe_latest(&mut self) -> Arc<Mailbox<V>> {
        let mb = Arc::new(Mailbox::default());
        self.subscribers.push(Subscriber::Latest(mb.clone()));
        mb
    }

    /// Subscribes a queue of every message.
    pub fn subscribe_every(&mut self, name: &str, capacity: usize) -> Receiver<Message<V>> {
        let (tx, rx) = sync_channel(capacity.max(1));
        self.subscribers.push(Subscriber::Every {
            name: name.to_string(),
            tx,
        });
        rx
    }

    /// Runs `consumer` on its own thread, fed by this stream. The handle returns the
    /// consumer's first error, if any.
    pub fn attach(
        &mut self,
        name: &str,
        mut consumer: Box<dyn Consumer<V>>,
        delivery: Delivery,
    ) -> JoinHandle<anyhow::Result<()>> {
        let thread_name = format!("consumer-{name}");
        match delivery {
            Delivery::Every { capacity } => {
                let rx = self.subscribe_every(name, capacity);
                std::thread::Builder::new()
                    .name(thread_name)
                    .spawn(move || {
                        for msg in rx {
                            dispatch(consumer.as_mut(), &msg)?;
                        }
                        Ok(())
                    })
                    .expect("spawn consumer thread")
            }
            Delivery::Latest => {
                let mb = self.subscribe_latest();
                std::thread::Builder::new()
                    .name(thread_name)
                    .spawn(move || {
                        while let Some(msg) = mb.wait() {
                            dispatch(consumer.as_mut(), &msg)?;
                        }
                        Ok(())
                    })
                    .expect("spawn consumer thread")
            }
        }
    }

    /// Sends to every subscriber. A queue that is full makes the solver wait; a consumer
    /// that has gone (it failed) is dropped and remembered in [`Broadcaster::lost`].
    pub fn publish(&mut self, msg: Message<V>) {
        let mut lost = Vec::new();
        self.subscribers.retain(|s| match s {
            Subscriber::Latest(mb) => {
                mb.put(&msg);
                true
            }
            Subscriber::Every { name, tx } => match tx.try_send(msg.clone()) {
                Ok(()) => true,
                Err(TrySendError::Full(m)) => {
                    let ok = tx.send(m).is_ok();
                    if !ok {
                        lost.push(name.clone());
                    }
                    ok
                }
                Err(TrySendError::Disconnected(_)) => {
                    lost.push(name.clone());
                    false
                }
            },
        });
        self.lost.extend(lost);
    }

    /// Consumers of every message that went away before the end.
    pub fn lost(&self) -> &[String] {
        &self.lost
    }

    /// Closes every queue (the consumer threads then finish).
    pub fn close(&mut self) {
        self.subscribers.clear();
    }
}

fn dispatch<V: Vector>(consumer: &mut dyn Consumer<V>, msg: &Message<V>) -> anyhow::Result<()> {
    match msg {
        Message::Start(h) => consumer.on_start(h),
        Message::Step(s) => consumer.on_step(s),
        Message::Pressures(s) => consumer.on_pressures(s),
        Message::Frame(f) => consumer.on_frame(f),
        Message::End(e) => consumer.on_end(e),
    }
}

/// A 2-D consumer fed the mid-plane of a 3-D run (the 3-D run's figures): each frame's layer of
/// particles nearest the tank's mid-breadth (z within [b/2 − d0/2, b/2 + d0/2)), with their
/// x and y, and the run header and end in the plane. Every 2-D figure and analysis then
/// reads the slice as it reads a 2-D run.
pub struct MidPlane {
    inner: Box<dyn Consumer>,
    /// The slice's lower and upper z (m), from the run header.
    window: (f64, f64),
}

impl MidPlane {
    pub fn new(inner: Box<dyn Consumer>) -> Self {
        Self {
            inner,
            window: (0.0, 0.0),
        }
    }

    /// The particles of `f` in the slice, in the plane.
    pub fn slice(f: &Frame<glam::DVec3>, window: (f64, f64)) -> Frame {
        let keep: Vec<usize> = (0..f.pos.len())
            .filter(|&i| (window.0..window.1).contains(&f.pos[i].z))
            .collect();
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        Frame {
            time: f.time,
            step: f.step,
            pos: keep.iter().map(|&i| f.pos[i].truncate()).collect(),
            vel: keep.iter().map(|&i| f.vel[i].truncate()).collect(),
            pressure: pick(&f.pressure),
            kind: keep.iter().map(|&i| f.kind[i]).collect(),
            free_surface: keep.iter().map(|&i| f.free_surface[i]).collect(),
            number_density: pick(&f.number_density),
            concentration: pick(&f.concentration),
            body: keep
                .iter()
                .filter_map(|&i| f.body.get(i).copied())
                .collect(),
            bodies: Vec::new(),
            probes: f.probes.clone(),
            grain_class: keep
                .iter()
                .filter_map(|&i| f.grain_class.get(i).copied())
                .collect(),
        }
    }
}

impl Consumer<glam::DVec3> for MidPlane {
    fn on_start(&mut self, h: &RunHeader<glam::DVec3>) -> anyhow::Result<()> {
        let (mid, half) = (0.5 * h.tank.z, 0.5 * h.params.d0);
        self.window = (mid - half, mid + half);
        let plane = RunHeader {
            scenario: h.scenario.clone(),
            params: h.params.in_plane(),
            tank: h.tank.truncate(),
            frame_interval: h.frame_interval,
            time_origin: h.time_origin,
            start_time: h.start_time,
            end_time: h.end_time,
            liquid: h.liquid,
            solid: h.solid,
            wall: h.wall,
            probes: h.probes.clone(),
            pressure_probes: h.pressure_probes.clone(),
        };
        self.inner.on_start(&plane)
    }
    fn on_step(&mut self, s: &StepStats) -> anyhow::Result<()> {
        self.inner.on_step(s)
    }
    fn on_frame(&mut self, f: &Frame<glam::DVec3>) -> anyhow::Result<()> {
        self.inner.on_frame(&Self::slice(f, self.window))
    }
    fn on_end(&mut self, e: &RunEnd<glam::DVec3>) -> anyhow::Result<()> {
        let end = RunEnd {
            outcome: e.outcome.clone(),
            steps: e.steps,
            time: e.time,
            wall_seconds: e.wall_seconds,
            timings: e.timings.clone(),
            last_good: e
                .last_good
                .as_ref()
                .map(|f| Arc::new(Self::slice(f, self.window))),
        };
        self.inner.on_end(&end)
    }
}
