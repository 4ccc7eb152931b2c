//! The worker processes: started from this very executable, watched, and always reaped.

use shared::ipc::{GroupId, Side};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How long workers get to leave after a shutdown command before they are killed.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(2);

/// One worker process.
#[derive(Debug)]
struct Worker {
    role: String,
    /// The pair and side of a search worker (`None` for the tracker).
    pair: Option<usize>,
    side: Option<Side>,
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

/// All workers of a group. Dropping it kills and reaps whatever is still running, so no
/// path out of the coordinator leaves a zombie or an orphan.
#[derive(Debug, Default)]
pub struct Children {
    workers: Vec<Worker>,
}

impl Children {
    /// Starts the two workers of every pair as `<executable> planner-fwd|planner-bwd ...`.
    pub fn spawn(executable: &Path, group: &GroupId, pairs: usize) -> Result<Self, std::io::Error> {
        let mut children = Children::default();
        for pair in 0..pairs {
            children.spawn_pair(executable, group, pair)?;
        }
        Ok(children)
    }

    /// Starts the two workers of `pair`.
    pub fn spawn_pair(
        &mut self,
        executable: &Path,
        group: &GroupId,
        pair: usize,
    ) -> Result<(), std::io::Error> {
        for side in Side::BOTH {
            let role = format!("planner-{}", side.name());
            let number = pair.to_string();
            self.start(
                executable,
                group,
                &role,
                &["--pair", &number],
                Some((pair, side)),
            )?;
        }
        Ok(())
    }

    /// Kills and reaps what is left of `pair` (the tracker for `None`), and forgets it.
    pub fn remove(&mut self, pair: Option<usize>) {
        for worker in self.workers.iter_mut().filter(|w| w.pair == pair) {
            if worker.exited.is_none() {
                let _ = worker.child.kill();
                worker.exited = worker.child.wait().ok();
            }
        }
        self.workers.retain(|w| w.pair != pair);
    }

    /// Starts `<executable> tracker ...`.
    pub fn spawn_tracker(
        &mut self,
        executable: &Path,
        group: &GroupId,
    ) -> Result<(), std::io::Error> {
        self.start(executable, group, "tracker", &[], None)
    }

    /// Starts `<executable> <role> --group G [args] --parent PID`.
    fn start(
        &mut self,
        executable: &Path,
        group: &GroupId,
        role: &str,
        args: &[&str],
        slot: Option<(usize, Side)>,
    ) -> Result<(), std::io::Error> {
        let child = Command::new(executable)
            .arg(role)
            .args(["--group", group.as_str()])
            .args(args)
            .args(["--parent", &std::process::id().to_string()])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()?;
        self.workers.push(Worker {
            role: format!("{role} {} (pid {})", args.join(" "), child.id()),
            pair: slot.map(|(pair, _)| pair),
            side: slot.map(|(_, side)| side),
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
                    role: worker.role.clone(),
                    status: status.to_string(),
                    pair: worker.pair,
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
                        tracing::warn!(role = %worker.role, "worker did not leave; killing it");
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
        self.workers
            .iter()
            .find(|w| w.pair == Some(pair) && w.side == Some(side) && w.exited.is_none())
            .map(|w| w.child.id())
    }

    /// Process ids of the workers, for tests and tools.
    pub fn pids(&self) -> Vec<u32> {
        self.workers.iter().map(|w| w.child.id()).collect()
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
