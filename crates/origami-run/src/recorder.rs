//! Recording beside the integration: accepted states go to a writer thread that computes their
//! energies, probes and frames and writes the files, in order and with the same arithmetic as in
//! line.

use crate::error::{Result, RunError};
use crate::recording::{Recorded, Recording};
use origami_scene::BuiltScene;
use std::path::Path;
use std::sync::mpsc::{sync_channel, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Bytes of state copies the queue to the writer thread may hold.
const QUEUE_BYTES: usize = 4 << 20;
/// States are handed over in batches (fewer wake-ups of the writer): up to this many bytes or
/// states, or whatever accumulated within [`BATCH_TIME`].
const BATCH_BYTES: usize = 64 << 10;
const BATCH_STATES: usize = 32;
const BATCH_TIME: Duration = Duration::from_millis(50);

/// One accepted state: time (or load factor), free positions, free velocities.
type State = (f64, Vec<f64>, Vec<f64>);

enum ToWriter {
    States(Vec<State>),
    Finish,
}

type WriterResult = (Recorded, Result<()>);

/// Records accepted states on a writer thread: the integration hands over a copy of each state and
/// goes on while the states before it are recorded ([`Recording`]). The queue is bounded
/// ([`QUEUE_BYTES`]): the integration waits when the writer falls behind. [`Recorder::finish`]
/// drains it and flushes every file; an error of the writer comes back from a later
/// [`Recorder::record`] or from `finish`.
pub struct Recorder {
    queue: Option<SyncSender<ToWriter>>,
    worker: Option<JoinHandle<WriterResult>>,
    pending: Vec<State>,
    batch: usize,
    last_sent: Instant,
    /// Time the integration spent on output: copying states, waiting for a full queue and for the
    /// writer to finish.
    pub output_time: Duration,
    /// What the writer reported (after [`Recorder::finish`]).
    pub recorded: Recorded,
}

/// The writer thread's loop: until `Finish`, an error, or the integration side is gone.
fn write_states(rec: &mut Recording<'_>, batches: std::sync::mpsc::Receiver<ToWriter>) -> Result<()> {
    for message in batches.iter() {
        let ToWriter::States(states) = message else { break };
        for (t, q, v) in states {
            rec.record(t, &q, &v)?;
        }
    }
    Ok(())
}

impl Recorder {
    /// Create the result files in `dir` and start the writer thread.
    pub fn new(built: &Arc<BuiltScene>, dir: &Path, static_run: bool) -> Result<Self> {
        let state_bytes = 16 * built.system.dof_free().max(1);
        let batch = (BATCH_BYTES / state_bytes).clamp(1, BATCH_STATES);
        let depth = (QUEUE_BYTES / (batch * state_bytes)).clamp(2, 64);
        let (queue, batches) = sync_channel::<ToWriter>(depth);
        let (ready_tx, ready) = sync_channel::<Result<()>>(1);
        let (built, dir) = (Arc::clone(built), dir.to_path_buf());
        let worker = std::thread::Builder::new()
            .name("origami-output".into())
            .spawn(move || -> WriterResult {
                let mut rec = match Recording::new(&built, &dir, static_run) {
                    Ok(rec) => rec,
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return (Recorded::default(), Ok(()));
                    }
                };
                let _ = ready_tx.send(Ok(()));
                let result = write_states(&mut rec, batches);
                let finished = rec.finish();
                (rec.recorded(), result.and(finished))
            })
            .map_err(|_| RunError::OutputThread("could not be started"))?;
        ready.recv().map_err(|_| RunError::OutputThread("stopped"))??;
        Ok(Recorder {
            queue: Some(queue),
            worker: Some(worker),
            pending: Vec::with_capacity(batch),
            batch,
            last_sent: Instant::now(),
            output_time: Duration::ZERO,
            recorded: Recorded::default(),
        })
    }

    /// Hand one accepted state to the writer thread (`urgent`: send at once, e.g. before a stop).
    pub fn record(&mut self, t: f64, q: &[f64], v: &[f64], urgent: bool) -> Result<()> {
        let start = Instant::now();
        self.pending.push((t, q.to_vec(), v.to_vec()));
        let sent = if self.pending.len() >= self.batch || self.last_sent.elapsed() >= BATCH_TIME || urgent {
            self.send()
        } else {
            Ok(())
        };
        self.output_time += start.elapsed();
        if sent.is_err() {
            // The writer stopped on an error: report it.
            return self.finish();
        }
        Ok(())
    }

    fn send(&mut self) -> std::result::Result<(), ()> {
        self.last_sent = Instant::now();
        if self.pending.is_empty() {
            return Ok(());
        }
        let states = std::mem::replace(&mut self.pending, Vec::with_capacity(self.batch));
        match &self.queue {
            Some(queue) => queue.send(ToWriter::States(states)).map_err(|_| ()),
            None => Err(()),
        }
    }

    /// Wait until the writer has recorded every state handed over, written the last one as a frame
    /// and flushed every file (at the end of every run, completed, failed or interrupted).
    pub fn finish(&mut self) -> Result<()> {
        let start = Instant::now();
        if self.send().is_ok() {
            if let Some(queue) = self.queue.take() {
                let _ = queue.send(ToWriter::Finish);
            }
        }
        self.queue = None;
        let r = match self.worker.take().map(|w| w.join()) {
            None => Ok(()),
            Some(Ok((recorded, r))) => {
                self.recorded = recorded;
                r
            }
            Some(Err(_)) => Err(RunError::OutputThread("panicked")),
        };
        self.output_time += start.elapsed();
        r
    }
}
