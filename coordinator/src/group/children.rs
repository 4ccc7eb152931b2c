//! The worker processes: started from this very executable, watched, and always reaped.

use shared::roles::Role;
use shared::{GroupId, Side};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long workers get to leave after a shutdown command before they are killed.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(2);

/// One worker process.
#[derive(Debug)]
struct Worker {
    role: Role,
    /// How the process shows in errors: its role and pid.
    name: String,
    child: Child,
    exited: Option<ExitStatus>,
}

/// A worker that is gone.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("worker {role} exited unexpectedly ({status})")]
pub struct WorkerExit {
    pub role: String,
    pub status: String,
    /// The pair of a search worker.
    pub pair: Option<usize>,
}

/// A child that could not be started.
#[derive(Debug, Clone, thiserror::Error)]
#[error("cannot start a worker from {}", executable.display())]
pub struct SpawnError {
    pub executable: PathBuf,
    #[source]
    pub source: Arc<std::io::Error>,
}

/// All workers of a group, started from one executable. Dropping it kills and reaps
/// whatever is still running, so no path out of the coordinator leaves a zombie or an
/// orphan.
#[derive(Debug)]
pub struct Children {
    executable: PathBuf,
    group: GroupId,
    workers: Vec<Worker>,
}

impl Children {
    /// Starts the two workers of every pair.
    pub fn spawn(executable: PathBuf, group: GroupId, pairs: usize) -> Result<Self, SpawnError> {
        let mut children = Children {
            executable,
            group,
            workers: Vec::new(),
        };
        for pair in 0..pairs {
            children.spawn_pair(pair)?;
        }
        Ok(children)
    }

    /// Starts the two workers of `pair`.
    pub fn spawn_pair(&mut self, pair: usize) -> Result<(), SpawnError> {
        for side in Side::BOTH {
            self.start(Role::Search { side, pair })?;
        }
        Ok(())
    }

    /// Kills and reaps what is left of `pair` (the tracker for `None`), and forgets it.
    pub fn remove(&mut self, pair: Option<usize>) {
        for worker in self.workers.iter_mut().filter(|w| w.pair() == pair) {
            if worker.exited.is_none() {
                let _ = worker.child.kill();
                worker.exited = worker.child.wait().ok();
            }
        }
        self.workers.retain(|w| w.pair() != pair);
    }

    /// Starts the tracker.
    pub fn spawn_tracker(&mut self) -> Result<(), SpawnError> {
        self.start(Role::Tracker)
    }

    /// Starts the executable in `role`, with this process as its parent.
    fn start(&mut self, role: Role) -> Result<(), SpawnError> {
        let child = Command::new(&self.executable)
            .args(role.args(&self.group, std::process::id()))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .map_err(|source| SpawnError {
                executable: self.executable.clone(),
                source: Arc::new(source),
            })?;
        self.workers.push(Worker {
            name: format!("{role} (pid {})", child.id()),
            role,
            child,
            exited: None,
        });
        Ok(())
    }

    /// Reaps any worker that has exited; the first one is an error.
    pub fn check(&mut self) -> Result<(), WorkerExit> {
        for worker in &mut self.workers {
            if worker.exited.is_none()
                && let Ok(Some(status)) = worker.child.try_wait()
            {
                worker.exited = Some(status);
                return Err(WorkerExit {
                    role: worker.name.clone(),
                    status: status.to_string(),
                    pair: worker.pair(),
                });
            }
        }
        Ok(())
    }

    /// Waits for every worker to leave (after a shutdown command), killing the ones that
    /// overstay.
    pub fn wait_all(&mut self) {
        let deadline = Instant::now() + SHUTDOWN_GRACE;
        for worker in &mut self.workers {
            while worker.exited.is_none() {
                match worker.child.try_wait() {
                    Ok(Some(status)) => worker.exited = Some(status),
                    Ok(None) if Instant::now() < deadline => {
                        std::thread::sleep(Duration::from_millis(2))
                    }
                    _ => {
                        tracing::warn!(worker = %worker.name, "worker did not leave; killing it");
                        let _ = worker.child.kill();
                        worker.exited = worker.child.wait().ok();
                        break;
                    }
                }
            }
        }
    }

    /// The running worker of `pair` on `side`.
    pub fn pid_of(&self, pair: usize, side: Side) -> Option<u32> {
        self.running(Role::Search { side, pair })
    }

    /// The running tracker.
    pub fn tracker_pid(&self) -> Option<u32> {
        self.running(Role::Tracker)
    }

    fn running(&self, role: Role) -> Option<u32> {
        self.workers
            .iter()
            .find(|w| w.role == role && w.exited.is_none())
            .map(|w| w.child.id())
    }

    /// Process ids of the workers, for tests and tools.
    pub fn pids(&self) -> Vec<u32> {
        self.workers.iter().map(|w| w.child.id()).collect()
    }
}

impl Worker {
    /// The pair of a search worker (`None` for the tracker).
    fn pair(&self) -> Option<usize> {
        match self.role {
            Role::Search { pair, .. } => Some(pair),
            Role::Tracker => None,
        }
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        for worker in &mut self.workers {
            if worker.exited.is_none() {
                let _ = worker.child.kill();
                let _ = worker.child.wait();
            }
        }
    }
}
