//! Groups of ranks and a work queue: independent problems (a sweep's grid points, a table pass of
//! the multiscale recursion) solved side by side, one per group of ranks.
//!
//! `MPI_COMM_WORLD` is split into groups of `k` consecutive ranks (`MPI_Comm_split` with color
//! `rank / k`; the last group is smaller when `k` does not divide the number of ranks), and PETSc
//! is initialised on the group's communicator ([`crate::petsc::Petsc::init_on`]), so that every
//! PETSc object and every collective of a solve stays inside its group.
//!
//! [`run_queue`] hands out the items of a list, most expensive first, to whichever group is free:
//! the next item is claimed from a counter in a one-sided MPI window on world rank 0
//! (`MPI_Fetch_and_op`, passive target), so that no rank is kept from solving to serve the
//! queue. Each group's first rank sends its results to world rank 0, which passes them on as
//! they arrive (the sweep rewrites `sweep.csv`) and, at the end, broadcasts every result to
//! every rank: all ranks return the same outcome. A stop (a signal on any rank of a group) is
//! recorded in the window too, and the other groups claim nothing more.

use mpi::collective::CommunicatorCollectives;
use mpi::point_to_point::{Destination, MatchedReceiveVec, Source};
use mpi::topology::{Communicator, SimpleCommunicator};
use mpi::traits::{AsRaw, Root};
use serde::{de::DeserializeOwned, Serialize};

/// Ranks of a group when the scene asks for more than one: unknowns per rank above which a
/// problem is shared by several ranks (the default of `--ranks-per-point`).
pub const UNKNOWNS_PER_RANK: usize = 50_000;

/// The default number of ranks per problem for problems of `unknowns` unknowns on `ranks`
/// ranks: one where a problem fits one rank, else enough ranks for [`UNKNOWNS_PER_RANK`] each
/// (at most all of them).
pub fn default_ranks_per_point(unknowns: usize, ranks: usize) -> usize {
    unknowns.div_ceil(UNKNOWNS_PER_RANK).clamp(1, ranks.max(1))
}

/// The world split into groups of ranks; this rank's group and its place in it.
pub struct Groups {
    world: SimpleCommunicator,
    group: SimpleCommunicator,
    /// This rank's group, `0 … count`.
    pub index: usize,
    /// The number of groups.
    pub count: usize,
    /// The ranks of a group (the last may have fewer).
    pub ranks_per_group: usize,
}

impl Groups {
    /// The world as one group: every problem on all ranks, one after the other.
    pub fn whole() -> Groups {
        let world = SimpleCommunicator::world();
        let size = world.size() as usize;
        Groups {
            world,
            group: SimpleCommunicator::world(),
            index: 0,
            count: 1,
            ranks_per_group: size,
        }
    }

    /// Splits the world into groups of `k` ranks (collective on the world).
    pub fn split(k: usize) -> Result<Groups, String> {
        let world = SimpleCommunicator::world();
        let size = world.size() as usize;
        if k == 0 || k > size {
            return Err(format!(
                "--ranks-per-point {k}: expected 1 … {size} (the number of MPI ranks)"
            ));
        }
        if k == size {
            return Ok(Groups::whole());
        }
        let rank = world.rank() as usize;
        let color = (rank / k) as i32;
        let group = world
            .split_by_color(mpi::topology::Color::with_value(color))
            .ok_or("MPI_Comm_split returned no communicator")?;
        Ok(Groups {
            world,
            group,
            index: rank / k,
            count: size.div_ceil(k),
            ranks_per_group: k,
        })
    }

    /// The communicator of this rank's group (PETSc's communicator).
    pub fn group(&self) -> &SimpleCommunicator {
        &self.group
    }

    /// This rank in the world.
    pub fn world_rank(&self) -> usize {
        self.world.rank() as usize
    }

    /// Whether this rank leads its group (its first rank: it prints and writes for the group).
    pub fn leads_group(&self) -> bool {
        self.group.rank() == 0
    }

    /// Waits for every rank of the world.
    pub fn barrier(&self) {
        self.world.barrier();
    }

    /// `text` of world rank 0 on every rank (collective on the world).
    pub fn broadcast_text(&self, text: String) -> String {
        broadcast_bytes(&self.world, text.into_bytes())
            .map(|b| String::from_utf8_lossy(&b).into_owned())
            .unwrap_or_default()
    }
}

/// `bytes` of rank 0 of `comm` on every rank of it.
fn broadcast_bytes(comm: &SimpleCommunicator, bytes: Vec<u8>) -> Option<Vec<u8>> {
    let root = comm.process_at_rank(0);
    let mut len = bytes.len() as u64;
    root.broadcast_into(&mut len);
    let mut buf = if comm.rank() == 0 {
        bytes
    } else {
        vec![0u8; len as usize]
    };
    if len > 0 {
        root.broadcast_into(&mut buf[..]);
    }
    Some(buf)
}

/// What a group's work on one item came to.
pub enum Claim<R> {
    /// A result (a failure of the item's own is a result too).
    Done(R),
    /// Stopped by a signal before the item was done (its progress saved where the work keeps
    /// it); the group claims nothing more.
    Stopped,
}

/// What [`run_queue`] did, the same on every rank.
#[derive(Debug)]
pub struct QueueOutcome<R> {
    /// Per item: its result (`None`: not done, stopped or never claimed).
    pub results: Vec<Option<R>>,
    /// Per item: the group that worked on it (`None`: not claimed).
    pub group_of: Vec<Option<usize>>,
    /// Items stopped by a signal while in progress.
    pub stopped_items: Vec<usize>,
    /// Whether the queue was stopped by a signal.
    pub stopped: bool,
}

/// The order in which items are handed out: most expensive first, ties in list order.
pub fn priority_order(costs: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| {
        costs[b]
            .partial_cmp(&costs[a])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    order
}

/// The messages of a group's first rank to world rank 0.
#[derive(serde::Serialize, serde::Deserialize)]
enum Message {
    Result {
        item: usize,
        group: usize,
        json: String,
    },
    Stopped {
        item: usize,
        group: usize,
    },
    Finished {
        error: Option<String>,
    },
}

/// The final outcome, broadcast from world rank 0.
#[derive(serde::Serialize, serde::Deserialize)]
struct Final {
    results: Vec<Option<String>>,
    group_of: Vec<Option<usize>>,
    stopped_items: Vec<usize>,
    stopped: bool,
    error: Option<String>,
}

/// World rank 0's record of the queue.
struct Ledger {
    results: Vec<Option<String>>,
    group_of: Vec<Option<usize>>,
    stopped_items: Vec<usize>,
    finished_groups: usize,
    first_error: Option<String>,
    any_stop: bool,
}

impl Ledger {
    fn record<R: DeserializeOwned>(
        &mut self,
        m: Message,
        on_result: &mut dyn FnMut(usize, &R),
    ) -> Result<(), String> {
        match m {
            Message::Result { item, group, json } => {
                let r: R = serde_json::from_str(&json)
                    .map_err(|e| format!("a result from group {group}: {e}"))?;
                on_result(item, &r);
                self.results[item] = Some(json);
                self.group_of[item] = Some(group);
            }
            Message::Stopped { item, group } => {
                self.group_of[item] = Some(group);
                self.stopped_items.push(item);
                self.any_stop = true;
            }
            Message::Finished { error } => {
                self.finished_groups += 1;
                if self.first_error.is_none() {
                    self.first_error = error;
                }
            }
        }
        Ok(())
    }
}

/// The shared counter of the queue: `[next position in the order, stop flag]` on world rank 0.
struct Counter {
    win: mpi::ffi::MPI_Win,
}

impl Counter {
    /// Collective on `comm`.
    fn new(comm: &SimpleCommunicator) -> Result<Counter, String> {
        let mut win = std::mem::MaybeUninit::<mpi::ffi::MPI_Win>::uninit();
        let mut base: *mut i64 = std::ptr::null_mut();
        let bytes = if comm.rank() == 0 { 16 } else { 0 };
        // SAFETY: MPI allocates the window's memory; the handles are valid while MPI is.
        let code = unsafe {
            mpi::ffi::MPI_Win_allocate(
                bytes,
                8,
                mpi::ffi::RSMPI_INFO_NULL,
                comm.as_raw(),
                &mut base as *mut *mut i64 as *mut std::ffi::c_void,
                win.as_mut_ptr(),
            )
        };
        if code != 0 {
            return Err(format!("MPI_Win_allocate failed (error {code})"));
        }
        let win = unsafe { win.assume_init() };
        if comm.rank() == 0 {
            // SAFETY: the window's 16 bytes on this rank, under an exclusive lock.
            unsafe {
                mpi::ffi::MPI_Win_lock(mpi::ffi::MPI_LOCK_EXCLUSIVE as i32, 0, 0, win);
                *base = 0;
                *base.add(1) = 0;
                mpi::ffi::MPI_Win_unlock(0, win);
            }
        }
        comm.barrier();
        Ok(Counter { win })
    }

    /// Adds `add` to slot `slot` on rank 0 and returns its value before (atomic).
    fn fetch_add(&self, slot: isize, add: i64) -> i64 {
        let mut before: i64 = 0;
        // SAFETY: one i64 at displacement `slot` of rank 0's window, under a shared lock
        // (accumulate operations are atomic per element).
        unsafe {
            mpi::ffi::MPI_Win_lock(mpi::ffi::MPI_LOCK_SHARED as i32, 0, 0, self.win);
            mpi::ffi::MPI_Fetch_and_op(
                &add as *const i64 as *const std::ffi::c_void,
                &mut before as *mut i64 as *mut std::ffi::c_void,
                mpi::ffi::RSMPI_INT64_T,
                0,
                slot,
                mpi::ffi::RSMPI_SUM,
                self.win,
            );
            mpi::ffi::MPI_Win_unlock(0, self.win);
        }
        before
    }

    /// Collective on the communicator of [`Counter::new`].
    fn free(mut self) {
        unsafe {
            mpi::ffi::MPI_Win_free(&mut self.win);
        }
    }
}

/// The pause between two looks at a message or a barrier that is not there yet.
const POLL: std::time::Duration = std::time::Duration::from_millis(5);

/// A barrier that waits with pauses instead of spinning (a rank done with its items leaves
/// the core to the ranks still solving).
fn patient_barrier(comm: &SimpleCommunicator) {
    let mut request = comm.immediate_barrier();
    loop {
        match request.test() {
            Ok(_) => return,
            Err(r) => {
                request = r;
                std::thread::sleep(POLL);
            }
        }
    }
}

const NEXT: isize = 0;
const STOP: isize = 1;

/// Runs the items `0 … costs.len()` over the groups, most expensive first (`costs`, the same on
/// every rank), and gathers their results.
///
/// `work(item)` is called on every rank of the group that claimed `item` (collective on the
/// group); `stop_requested()` is asked before each claim (collective on the group: a signal on
/// any of its ranks). On world rank 0, `on_result(item, &result)` sees each result as it
/// arrives. Collective on the world; every rank returns the same outcome. An error of `work`
/// on a group ends the queue (the other groups finish their items) and is returned everywhere.
pub fn run_queue<R: Serialize + DeserializeOwned>(
    groups: &Groups,
    costs: &[f64],
    work: &mut dyn FnMut(usize) -> Result<Claim<R>, String>,
    stop_requested: &mut dyn FnMut() -> bool,
    on_result: &mut dyn FnMut(usize, &R),
) -> Result<QueueOutcome<R>, String> {
    let n = costs.len();
    let order = priority_order(costs);
    let comm = groups.world.duplicate();
    let counter = Counter::new(&comm)?;
    let root = groups.world_rank() == 0;
    let leader = groups.leads_group();
    let g = groups.index;

    // World rank 0's record of what happened (filled from its own group and the messages).
    let mut ledger = Ledger {
        results: vec![None; n],
        group_of: vec![None; n],
        stopped_items: Vec::new(),
        finished_groups: 0,
        first_error: None,
        any_stop: false,
    };
    let send = |m: &Message| {
        let text = serde_json::to_vec(m).expect("a queue message serializes");
        comm.process_at_rank(0).send(&text[..]);
    };

    let mut error: Option<String> = None;
    let mut stopped_here = false;
    loop {
        // Messages that came in while this rank was solving.
        if root {
            while let Some(probed) = comm.any_process().immediate_matched_probe() {
                let (bytes, _) = probed.matched_receive_vec::<u8>();
                let m: Message = serde_json::from_slice(&bytes)
                    .map_err(|e| format!("a message of the work queue: {e}"))?;
                ledger.record(m, on_result)?;
            }
        }
        let stop = stop_requested();
        let mut position: i64 = -1;
        if leader {
            if stop {
                counter.fetch_add(STOP, 1);
            } else if counter.fetch_add(STOP, 0) == 0 {
                position = counter.fetch_add(NEXT, 1);
            }
        }
        groups
            .group
            .process_at_rank(0)
            .broadcast_into(&mut position);
        if stop {
            stopped_here = true;
        }
        if position < 0 || position as usize >= n {
            break;
        }
        let item = order[position as usize];
        match work(item) {
            Ok(Claim::Done(r)) => {
                if leader {
                    let json = serde_json::to_string(&r).map_err(|e| e.to_string())?;
                    let m = Message::Result {
                        item,
                        group: g,
                        json,
                    };
                    if root {
                        ledger.record(m, on_result)?;
                    } else {
                        send(&m);
                    }
                }
            }
            Ok(Claim::Stopped) => {
                stopped_here = true;
                if leader {
                    counter.fetch_add(STOP, 1);
                    let m = Message::Stopped { item, group: g };
                    if root {
                        ledger.record(m, on_result)?;
                    } else {
                        send(&m);
                    }
                }
                break;
            }
            Err(e) => {
                if leader {
                    counter.fetch_add(STOP, 1);
                }
                error = Some(e);
                break;
            }
        }
    }
    if leader && !root {
        send(&Message::Finished {
            error: error.clone(),
        });
    }
    if root {
        if error.is_some() {
            ledger.first_error = error.clone();
        }
        // Every other group's first rank ends with `Finished`. Polled with pauses: a blocking
        // receive would spin and take a core from the groups still solving where ranks share
        // cores.
        while ledger.finished_groups + 1 < groups.count {
            let Some(probed) = comm.any_process().immediate_matched_probe() else {
                std::thread::sleep(POLL);
                continue;
            };
            let (bytes, _) = probed.matched_receive_vec::<u8>();
            let m: Message = serde_json::from_slice(&bytes)
                .map_err(|e| format!("a message of the work queue: {e}"))?;
            ledger.record(m, on_result)?;
        }
        ledger.any_stop |= stopped_here;
    }
    // Whether a stop was recorded: a group that claimed nothing more after another's signal.
    let flagged = if root {
        counter.fetch_add(STOP, 0) > 0
    } else {
        false
    };
    patient_barrier(&comm);
    counter.free();
    let text = if root {
        serde_json::to_string(&Final {
            results: ledger.results,
            group_of: ledger.group_of,
            stopped_items: ledger.stopped_items,
            stopped: ledger.any_stop || flagged,
            error: ledger.first_error,
        })
        .map_err(|e| e.to_string())?
    } else {
        String::new()
    };
    let text = broadcast_bytes(&comm, text.into_bytes()).unwrap_or_default();
    let fin: Final =
        serde_json::from_slice(&text).map_err(|e| format!("the outcome of the work queue: {e}"))?;
    if let Some(e) = fin.error {
        return Err(e);
    }
    let results = fin
        .results
        .into_iter()
        .map(|r| r.map(|j| serde_json::from_str(&j)).transpose())
        .collect::<Result<Vec<Option<R>>, _>>()
        .map_err(|e| format!("the outcome of the work queue: {e}"))?;
    Ok(QueueOutcome {
        results,
        group_of: fin.group_of,
        stopped_items: fin.stopped_items,
        stopped: fin.stopped,
    })
}

/// Serde of `f64` by its bits, so that a value crosses the queue exactly (NaN included).
pub mod exact {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u64(x.to_bits())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        u64::deserialize(d).map(f64::from_bits)
    }

    /// The same for `Option<f64>`.
    pub mod option {
        use serde::{Deserialize, Deserializer, Serializer};

        pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
            match x {
                Some(x) => s.serialize_some(&x.to_bits()),
                None => s.serialize_none(),
            }
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
            Option::<u64>::deserialize(d).map(|b| b.map(f64::from_bits))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_most_expensive_items_go_first_and_ties_keep_their_order() {
        assert_eq!(priority_order(&[1.0, 5.0, 1.0, 3.0, 5.0]), [1, 4, 3, 0, 2]);
        assert!(priority_order(&[]).is_empty());
    }

    #[test]
    fn one_rank_per_point_unless_the_problem_is_large() {
        assert_eq!(default_ranks_per_point(10_000, 64), 1);
        assert_eq!(default_ranks_per_point(120_000, 64), 3);
        assert_eq!(default_ranks_per_point(10_000_000, 8), 8);
        assert_eq!(default_ranks_per_point(0, 1), 1);
    }

    #[test]
    fn values_cross_the_queue_bit_for_bit() {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct V {
            #[serde(with = "exact")]
            a: f64,
            #[serde(with = "exact::option")]
            b: Option<f64>,
            #[serde(with = "exact::option")]
            c: Option<f64>,
        }
        let v = V {
            a: 0.1 + 0.2,
            b: Some(f64::NAN),
            c: None,
        };
        let back: V = serde_json::from_str(&serde_json::to_string(&v).unwrap()).unwrap();
        assert_eq!(back.a.to_bits(), v.a.to_bits());
        assert!(back.b.unwrap().is_nan() && back.c.is_none());
    }
}
