//! The sampled-data loop on two threads, with the same bits as on one.
//!
//! In the sampled loop only the controller and the plant form the feedback
//! chain: the reference at `t_k` is a function of `t_k` alone, and what the
//! recorders do with sample `k` (forward kinematics of `q_k`, metrics, a CSV
//! row) feeds nothing back. [`SampledLoop::run_pipelined`] therefore runs
//! steps 1, 2, 4, 5, 7 and 8 of every sample (module docs of
//! [`runner`](super)) on the calling thread, and hands steps 3 and 6 to one
//! worker thread: the worker computes the reference of the samples ahead,
//! and records the samples behind. Samples travel in chunks of
//! [`Pipeline::chunk`] samples, [`Pipeline::depth`] chunks in flight, all
//! allocated before the first sample; no sample allocates on either thread.
//!
//! **Same bits.** Each quantity is computed by the same function on the same
//! inputs as in [`SampledLoop::step`], and each thread does its part in
//! sample order: the recorders see exactly the records of the one-thread
//! loop, and the outcome is the same (tests: `sim/tests/core_pipelined.rs`).
//! Errors too: a refused reference point at sample `k` is the run's error
//! after samples `0..k` were recorded, a recorder's error is the run's error
//! (the calling thread may have run a few chunks further, which an error
//! discards anyway), and a divergence at sample `k` ends the run after
//! samples `0..k` were recorded.
//!
//! **When it pays.** When a second core is free: the calling thread then
//! does only the feedback chain. On one core the two threads take turns and
//! the run is slower than [`SampledLoop::run`]. Parallel sweeps that already
//! keep every core busy should run [`SampledLoop::run`].

use std::collections::VecDeque;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use adaptive_ctrl::{AdaptiveSummary, Controller, Reference};
use robot_model::RobotDynamics;

use super::task_space::TaskRecords;
use super::{RunOutcome, SampledLoop, StepResult};
use crate::SimError;
use crate::plant::Plant;
use crate::record::{Recorder, SampleRecord};
use crate::trajectory::Trajectory;

/// Shape of the two-thread pipeline of [`SampledLoop::run_pipelined`].
/// Neither field changes any result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pipeline {
    /// Samples per chunk (`>= 1`). Default 1024: a chunk of the paper
    /// scenario is about 0.15 ms of the calling thread's work, so the two
    /// hand-offs per chunk cost well under 1% of it, and four chunks of
    /// about 0.2 MB stay in the L2 cache.
    pub chunk: usize,
    /// Chunks in flight (`>= 2`, so that one thread fills a chunk while the
    /// other works on another). Default 4: the worker stays up to three
    /// chunks ahead with the references, so a short stall of either thread
    /// does not stop the other.
    pub depth: usize,
}

impl Default for Pipeline {
    fn default() -> Self {
        Self {
            chunk: 1024,
            depth: 4,
        }
    }
}

impl Pipeline {
    /// Check both fields.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.chunk == 0 {
            return Err(SimError::InvalidCount {
                field: "pipeline.chunk",
                value: 0,
                reason: "must be >= 1",
            });
        }
        if self.depth < 2 {
            return Err(SimError::InvalidCount {
                field: "pipeline.depth",
                value: self.depth as u64,
                reason: "must be >= 2",
            });
        }
        Ok(())
    }
}

/// A chunk of consecutive samples `start .. start + len`: their references
/// (written by the worker), then their results (written by the calling
/// thread), then recorded by the worker.
struct Chunk {
    start: u64,
    /// Samples with a reference (the rest of the chunk is unused).
    len: usize,
    /// The reference of sample `start + len` was refused: the run's error
    /// once the calling thread gets there.
    ref_error: Option<SimError>,
    /// Samples the calling thread ran (`<= len`).
    done: usize,
    /// The calling thread's last chunk: the worker records it and stops.
    last: bool,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    p_d: Vec<f64>,
    /// Whether the record of each sample carries summaries: the recorder's
    /// `wants_summaries` (worker), then also the loop's `record_summaries`
    /// (calling thread).
    want: Vec<bool>,
    /// The plant state `[q_k, qd_k]` of each sample, one row of `2 dof`
    /// after the other (one copy per sample).
    x: Vec<f64>,
    u: Vec<f64>,
    summaries: Vec<AdaptiveSummary>,
}

impl Chunk {
    fn new(size: usize, dof: usize, task_dim: usize, n_summaries: usize) -> Self {
        Self {
            start: 0,
            len: 0,
            ref_error: None,
            done: 0,
            last: false,
            q_d: vec![0.0; size * dof],
            qd_d: vec![0.0; size * dof],
            qdd_d: vec![0.0; size * dof],
            p_d: vec![0.0; size * task_dim],
            want: vec![false; size],
            x: vec![0.0; size * 2 * dof],
            u: vec![0.0; size * dof],
            summaries: vec![AdaptiveSummary::default(); size * n_summaries],
        }
    }
}

/// A first-in first-out hand-off of chunks between the two threads, its
/// storage allocated once (it never holds more than `depth` chunks).
/// Closing it (either side, also when a thread unwinds) wakes the other.
struct Handoff {
    state: Mutex<HandoffState>,
    ready: Condvar,
    /// Chunks queued, or `usize::MAX` once closed: what a waiting receiver
    /// polls without taking the lock.
    signal: AtomicUsize,
}

struct HandoffState {
    queue: VecDeque<Box<Chunk>>,
    closed: bool,
    /// The receiver sleeps on `ready`: a send must wake it. Tracked so that a
    /// send to a receiver that is awake costs no system call.
    waiting: bool,
}

/// How long a receiver polls before it goes to sleep. A chunk of the paper
/// scenario takes the calling thread about 0.15 ms and the worker about
/// 0.09 ms, so the worker waits about 0.06 ms for each: polling through
/// that spares the calling thread a wake-up system call per chunk (about
/// 3% of its time when the worker slept after some 50 us).
const SPIN: Duration = Duration::from_millis(1);

/// Polls between two looks at the clock and a yield of the processor (so
/// that on one core the other thread gets to run).
const POLLS_PER_YIELD: u32 = 64;

impl Handoff {
    fn new(capacity: usize) -> Self {
        Self {
            state: Mutex::new(HandoffState {
                queue: VecDeque::with_capacity(capacity),
                closed: false,
                waiting: false,
            }),
            ready: Condvar::new(),
            signal: AtomicUsize::new(0),
        }
    }

    fn lock(&self) -> MutexGuard<'_, HandoffState> {
        // A thread that panicked holding the lock left the queue consistent
        // (every critical section is a push, a pop or a flag).
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Queue `chunk` (dropped if the hand-off is closed).
    fn send(&self, chunk: Box<Chunk>) {
        let mut s = self.lock();
        if s.closed {
            return;
        }
        s.queue.push_back(chunk);
        self.signal.store(s.queue.len(), Ordering::Release);
        if s.waiting {
            s.waiting = false;
            drop(s);
            self.ready.notify_one();
        }
    }

    /// The next chunk, waiting for it; `None` once closed and empty.
    fn recv(&self) -> Option<Box<Chunk>> {
        let start = Instant::now();
        'poll: loop {
            for _ in 0..POLLS_PER_YIELD {
                if self.signal.load(Ordering::Acquire) != 0 {
                    break 'poll;
                }
                std::hint::spin_loop();
            }
            if start.elapsed() > SPIN {
                break;
            }
            std::thread::yield_now();
        }
        let mut s = self.lock();
        loop {
            if let Some(c) = s.queue.pop_front() {
                if !s.closed {
                    self.signal.store(s.queue.len(), Ordering::Release);
                }
                return Some(c);
            }
            if s.closed {
                return None;
            }
            s.waiting = true;
            s = self.ready.wait(s).unwrap_or_else(|e| e.into_inner());
        }
    }

    fn close(&self) {
        let mut s = self.lock();
        s.closed = true;
        self.signal.store(usize::MAX, Ordering::Release);
        drop(s);
        self.ready.notify_all();
    }
}

/// Closes both hand-offs when dropped: when a thread is done, fails or
/// unwinds, the other one does not wait for it forever.
struct CloseOnDrop<'h>(&'h Handoff, &'h Handoff);

impl Drop for CloseOnDrop<'_> {
    fn drop(&mut self) {
        self.0.close();
        self.1.close();
    }
}

/// What the worker needs: the reference, the plant and task space for the
/// points of the records, and the run's constants.
struct Worker<'w, R, T> {
    plant: &'w Plant<R>,
    trajectory: &'w T,
    task: &'w TaskRecords<R>,
    ts: f64,
    n_samples: u64,
    dof: usize,
    task_dim: usize,
    n_summaries: usize,
}

impl<R, T> Worker<'_, R, T>
where
    R: RobotDynamics,
    T: Trajectory,
{
    /// Record the chunks that come back from the calling thread and refill
    /// them with the references of the samples ahead, until the last chunk.
    fn run<Rec: Recorder + ?Sized>(
        &self,
        recorder: &mut Rec,
        chunk_size: usize,
        start_k: u64,
        to_main: &Handoff,
        from_main: &Handoff,
    ) -> Result<(), SimError> {
        let mut p = vec![0.0; self.task.dim()];
        let mut p_d = vec![0.0; self.task.dim()];
        // The next sample without a reference; `n_samples` once there is none
        // to compute (all computed, or one refused).
        let mut next = start_k;
        while let Some(mut chunk) = from_main.recv() {
            self.record(&chunk, recorder, &mut p, &mut p_d)?;
            if chunk.last {
                return Ok(());
            }
            if next < self.n_samples {
                self.fill(&mut chunk, next, chunk_size, recorder);
                next = if chunk.ref_error.is_some() {
                    self.n_samples
                } else {
                    next + chunk.len as u64
                };
                to_main.send(chunk);
            }
        }
        // Closed by the calling thread: it stopped (its own error) or unwound.
        Ok(())
    }

    /// Step 3 for the samples `start ..`, at most `chunk_size` of them.
    fn fill<Rec: Recorder + ?Sized>(
        &self,
        c: &mut Chunk,
        start: u64,
        chunk_size: usize,
        recorder: &Rec,
    ) {
        let (n, td) = (self.dof, self.task_dim);
        let len = (self.n_samples - start).min(chunk_size as u64) as usize;
        c.start = start;
        c.len = len;
        c.done = 0;
        c.ref_error = None;
        for j in 0..len {
            let k = start + j as u64;
            let t = k as f64 * self.ts;
            let r = (j * n)..(j + 1) * n;
            if let Err(e) = self.trajectory.sample(
                t,
                &mut c.q_d[r.clone()],
                &mut c.qd_d[r.clone()],
                &mut c.qdd_d[r],
                &mut c.p_d[j * td..(j + 1) * td],
            ) {
                c.len = j;
                c.ref_error = Some(e);
                return;
            }
            c.want[j] = recorder.wants_summaries(k, self.n_samples);
        }
    }

    /// Step 6 for the samples the calling thread ran.
    fn record<Rec: Recorder + ?Sized>(
        &self,
        c: &Chunk,
        recorder: &mut Rec,
        p: &mut [f64],
        p_d_mapped: &mut [f64],
    ) -> Result<(), SimError> {
        let (n, td, ns) = (self.dof, self.task_dim, self.n_summaries);
        for j in 0..c.done {
            let k = c.start + j as u64;
            let t = k as f64 * self.ts;
            let r = (j * n)..(j + 1) * n;
            let (q, qd) = c.x[2 * j * n..2 * (j + 1) * n].split_at(n);
            self.task.p(self.plant, t, q, p);
            let reference = &c.p_d[j * td..(j + 1) * td];
            let p_d = self
                .task
                .p_d(self.plant, &c.q_d[r.clone()], reference, p_d_mapped);
            recorder.record(&SampleRecord {
                k,
                n_samples: self.n_samples,
                t,
                q,
                qd,
                q_d: &c.q_d[r.clone()],
                qd_d: &c.qd_d[r.clone()],
                p,
                p_d,
                u: &c.u[r],
                summaries: if c.want[j] {
                    &c.summaries[j * ns..(j + 1) * ns]
                } else {
                    &[]
                },
            })?;
        }
        Ok(())
    }
}

impl<R, C, T> SampledLoop<'_, R, C, T>
where
    R: RobotDynamics + Sync,
    C: Controller,
    T: Trajectory + Sync,
{
    /// Run to the end like [`run`](Self::run), with the references and the
    /// recording on a worker thread (module docs of
    /// [`pipelined`](crate::runner::pipelined)): the same records in the same
    /// order, the same outcome, the same errors.
    ///
    /// Errors: an invalid `pipeline` (before any sample); otherwise those of
    /// [`run`](Self::run). A panic of the recorder or the trajectory on the
    /// worker is resumed on the calling thread.
    pub fn run_pipelined<Rec: Recorder + Send + ?Sized>(
        mut self,
        recorder: &mut Rec,
        pipeline: &Pipeline,
    ) -> Result<RunOutcome, SimError> {
        pipeline.validate()?;
        if self.progress.status.is_some() || self.progress.k >= self.cfg.n_samples {
            return self.run(recorder);
        }
        // The worker reads the task space while this thread runs the loop.
        let task = self.task.take();
        let worker = Worker {
            plant: self.ode.plant(),
            trajectory: self.trajectory,
            task: &task,
            ts: self.cfg.ts,
            n_samples: self.cfg.n_samples,
            dof: self.dof,
            task_dim: self.buf.p_d.len(),
            n_summaries: self.buf.summaries.len(),
        };
        let to_main = Handoff::new(pipeline.depth);
        let from_main = Handoff::new(pipeline.depth);
        for _ in 0..pipeline.depth {
            // Empty chunks: the worker records nothing and fills them.
            from_main.send(Box::new(Chunk::new(
                pipeline.chunk,
                worker.dof,
                worker.task_dim,
                worker.n_summaries,
            )));
        }
        let start_k = self.progress.k;
        let (main_result, worker_result) = std::thread::scope(|s| {
            let handle = s.spawn(|| {
                let _close = CloseOnDrop(&to_main, &from_main);
                worker.run(recorder, pipeline.chunk, start_k, &to_main, &from_main)
            });
            let main_result = {
                let _close = CloseOnDrop(&to_main, &from_main);
                self.drive(&to_main, &from_main)
            };
            let worker_result = match handle.join() {
                Ok(r) => r,
                Err(panic) => std::panic::resume_unwind(panic),
            };
            (main_result, worker_result)
        });
        // The worker records only samples the calling thread ran, so its
        // error (a recorder's) is at an earlier sample than the calling
        // thread's (a refused reference point): the one-thread loop would
        // have stopped at it first.
        self.task = task;
        worker_result?;
        main_result?;
        Ok(self.into_outcome())
    }

    /// The calling thread's part: every chunk the worker filled, sample by
    /// sample, until the run ends, the worker stops, or a reference is
    /// refused (the `Err`).
    fn drive(&mut self, to_main: &Handoff, from_main: &Handoff) -> Result<(), SimError> {
        let n = self.dof;
        let ns = self.buf.summaries.len();
        while let Some(mut chunk) = to_main.recv() {
            let c = &mut *chunk;
            let mut finished = false;
            for j in 0..c.len {
                let k = self.progress.k;
                let t = k as f64 * self.cfg.ts;
                if self.progress.stop_requested() {
                    self.progress.interrupt(t);
                    finished = true;
                    break;
                }
                if let Some(r) = self.check_state() {
                    self.progress.diverge(t, r);
                    finished = true;
                    break;
                }
                let rows = (j * n)..(j + 1) * n;
                let want = self.record_summaries && c.want[j];
                let reference = Reference {
                    q: &c.q_d[rows.clone()],
                    qd: &c.qd_d[rows.clone()],
                    qdd: &c.qdd_d[rows.clone()],
                };
                if let Some(r) = self.control(t, Some(reference), want) {
                    self.progress.diverge(t, r);
                    finished = true;
                    break;
                }
                c.want[j] = want;
                if want {
                    c.summaries[j * ns..(j + 1) * ns].copy_from_slice(&self.buf.summaries);
                }
                c.x[2 * j * n..2 * (j + 1) * n].copy_from_slice(&self.x);
                c.u[rows].copy_from_slice(&self.ode.u);
                c.done = j + 1;
                self.progress.samples_run += 1;
                self.advance_plant(t);
            }
            let refused = if finished { None } else { c.ref_error.take() };
            if !finished && refused.is_none() && self.progress.k == self.cfg.n_samples {
                let t = self.progress.k as f64 * self.cfg.ts;
                let _: StepResult = self.finish(t);
                finished = true;
            }
            c.last = finished || refused.is_some();
            from_main.send(chunk);
            if let Some(e) = refused {
                return Err(e);
            }
            if finished {
                return Ok(());
            }
        }
        // Closed by the worker: it stopped with its own error.
        Ok(())
    }
}
