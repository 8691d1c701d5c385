//! The one place where consumers are plugged into a run's stream, for the headless run
//! and the window alike: each consumer is named (for error messages), attached with a
//! bounded queue of every message, and joined at the end with its error, if any.

use crate::space::Vector;
use crate::stream::{Broadcaster, Consumer, Delivery};
use anyhow::Context;
use glam::DVec2;
use std::thread::JoinHandle;

/// Messages a consumer may fall behind the solver before the solver waits for it.
pub const QUEUE: usize = 256;

/// A stream being wired: the broadcaster the solver will publish into, and the
/// consumers attached to it so far.
pub struct Wiring<V: Vector = DVec2> {
    stream: Broadcaster<V>,
    attached: Vec<(String, JoinHandle<anyhow::Result<()>>)>,
}

impl<V: Vector> Default for Wiring<V> {
    fn default() -> Self {
        Self {
            stream: Broadcaster::default(),
            attached: Vec::new(),
        }
    }
}

/// The consumers of a running stream, to wait for once the solver is done.
pub struct Attached(Vec<(String, JoinHandle<anyhow::Result<()>>)>);

impl<V: Vector> Wiring<V> {
    pub fn new() -> Self {
        Self::default()
    }

    /// Attaches `consumer` for every message (nothing is lost; a slow consumer holds the
    /// solver up by at most [`QUEUE`] messages). `name` appears in its errors.
    pub fn attach(&mut self, name: &str, consumer: Box<dyn Consumer<V>>) {
        let handle = self
            .stream
            .attach(name, consumer, Delivery::Every { capacity: QUEUE });
        self.attached.push((name.to_string(), handle));
    }

    /// The stream for the solver, and the consumers to join after it.
    pub fn finish(self) -> (Broadcaster<V>, Attached) {
        (self.stream, Attached(self.attached))
    }
}

impl Attached {
    /// Waits for every consumer; the first one that failed gives the error, with its name.
    pub fn join(self) -> anyhow::Result<()> {
        let mut first_error = None;
        for (name, handle) in self.0 {
            let result = match handle.join() {
                Ok(r) => r.with_context(|| format!("writing {name}")),
                Err(_) => Err(anyhow::anyhow!("the {name} consumer panicked")),
            };
            if let Err(e) = result {
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }
}
