//! The coordinator's ends of the group's services: it creates every service before any worker
//! starts, so that the workers only open them.

use super::error::GroupError;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use search::NodeId;
use shared::*;
use std::time::Duration;

/// How long a command waits for room in a worker's full buffer. A worker reads its commands
/// at every step and is sent at most a start and a stop per query, so one that leaves its
/// buffer full this long is dead or stuck: the command is dropped for it, and the pair
/// replaced ([`super::GroupPlanner::command_pair`]), where waiting for room hung the group
/// when a worker died while its partner answered alone.
pub const COMMAND_PATIENCE: Duration = Duration::from_millis(100);

/// Waits for room in a full command buffer up to [`COMMAND_PATIENCE`], giving the core
/// away between tries.
fn wait_for_room(info: &BackpressureInfo) -> BackpressureAction {
    if info.elapsed_time >= COMMAND_PATIENCE {
        return BackpressureAction::DiscardData;
    }
    std::thread::yield_now();
    BackpressureAction::Retry
}

pub struct Ports {
    /// The move masks, to every worker of every pair.
    pub map: Sender<[u8], MapHeader>,
    /// Per pair, to its two workers.
    pub commands: Vec<Sender<Command, ()>>,
    pub reports: Subscriber<Ipc, Report, ()>,
    pub halves: Subscriber<Ipc, [NodeId], HalfHeader>,
    pub wake: Listener<Ipc>,
    /// The closed-set streams run between workers only; the coordinator keeps them alive.
    _closed: Vec<ClosedService>,
}

impl Ports {
    pub fn create(node: &IpcNode, pairs: usize, map_len: usize) -> Result<Self, IpcError> {
        let access = Access::Create { pairs };
        let mut commands = Vec::new();
        let mut every_worker = Vec::new();
        let mut closed = Vec::new();
        for pair in 0..pairs as u32 {
            let mut wake_pair = Vec::new();
            for side in Side::BOTH {
                let wake = wake_service(node, &names::wake(pair, side), access)?;
                let notifier = || -> Result<Notifier<Ipc>, IpcError> {
                    wake.notifier_builder()
                        .create()
                        .map_err(ipc_err("notify a worker"))
                };
                wake_pair.push(notifier()?);
                every_worker.push(notifier()?);
                closed.push(closed_service(node, pair, side, access)?);
            }
            commands.push(Sender::new(
                command_service(node, pair, access)?
                    .publisher_builder()
                    .set_backpressure_handler(wait_for_room)
                    .create()
                    .map_err(ipc_err("publish commands"))?,
                wake_pair,
                "a command",
            ));
        }
        Ok(Ports {
            map: Sender::new(
                map_service(node, access)?
                    .publisher_builder()
                    .initial_max_slice_len(map_len)
                    .create()
                    .map_err(ipc_err("publish the map"))?,
                every_worker,
                "the map",
            ),
            commands,
            reports: report_service(node, access)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to reports"))?,
            halves: half_service(node, access)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to half paths"))?,
            wake: wake_service(node, names::COORDINATOR_WAKE, access)?
                .listener_builder()
                .create()
                .map_err(ipc_err("listen for wake-ups"))?,
            _closed: closed,
        })
    }

    /// Whether a report or a half path waits (an error counts as news: the next receive
    /// says it).
    pub fn has_news(&self) -> bool {
        self.reports.has_samples().unwrap_or(true) || self.halves.has_samples().unwrap_or(true)
    }

    /// Polls for a report or a half path for a short while before the coordinator blocks:
    /// an answer is often microseconds away ([`shared::spin`]).
    pub fn spin_for_news(
        &self,
        patience: Duration,
        elsewhere: impl Fn() -> bool,
    ) -> Result<bool, IpcError> {
        transport::spin::poll_for(patience, || {
            Ok(self
                .reports
                .has_samples()
                .map_err(ipc_err("poll reports"))?
                || self
                    .halves
                    .has_samples()
                    .map_err(ipc_err("poll half paths"))?
                || elsewhere())
        })
    }

    /// Sleeps until the workers or `requests` wake the coordinator, or `timeout` passes;
    /// takes both listeners' wake-ups. False on a termination request (which the wait
    /// takes: it is not seen again).
    pub fn wait_with(&self, requests: &Listener<Ipc>, timeout: Duration) -> Result<bool, IpcError> {
        let waitset = WaitSetBuilder::new()
            .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
            .create::<Ipc>()
            .map_err(ipc_err("create a waitset"))?;
        let _workers = waitset
            .attach_notification(&self.wake)
            .map_err(ipc_err("attach the workers' wake-up"))?;
        let _requests = waitset
            .attach_notification(requests)
            .map_err(ipc_err("attach the requests' wake-up"))?;
        let result = waitset
            .wait_and_process_once_with_timeout(|_| CallbackProgression::Stop, timeout)
            .map_err(ipc_err("wait for the workers and for requests"))?;
        drain(&self.wake)?;
        drain(requests)?;
        Ok(result != WaitSetRunResult::TerminationRequest)
    }

    /// Publishes a command to both workers of a pair, and wakes them with `wake` (a stop
    /// that wants no answer goes without: a searching worker reads it at its next step, it
    /// never blocks, and an idle one has no use for it); how many workers got it. More
    /// receivers than two are tools listening in; fewer means a worker is gone or stuck.
    pub fn command(&self, pair: usize, command: Command, wake: bool) -> Result<usize, GroupError> {
        let delivered = self.commands[pair].publish(command)?;
        if wake && delivered > 0 {
            self.commands[pair].wake()?;
        }
        Ok(delivered)
    }
}
