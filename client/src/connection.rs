//! One connection to a server: the client's ports on its services, and the waits.

use crate::{Answer, ClientError, Sample, Smooth};
use iceoryx2::port::client::Client as ClientPort;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use search::frame::MapFrame;
use std::time::{Duration, Instant};
use transport::ipc_err;
use transport::process::process_alive;
use twinstar_api::services::{self, Access};
use twinstar_api::{
    Ipc, MapPatch, PatchAck, PlanAnswer, PlanQuery, Point, ServerStatus, Smoothing, Status,
};

/// How long a call polls for its answer before it blocks: a short query's answer comes
/// within microseconds, and waking a blocked process costs some 10 us.
const SPIN: Duration = Duration::from_micros(50);
/// How often a waiting call checks that the server still lives.
const LIVENESS_CHECK: Duration = Duration::from_millis(20);

/// A map publisher's ports: its patches and the server's word on them.
struct MapPorts {
    patches: Publisher<Ipc, [u8], MapPatch>,
    acks: Subscriber<Ipc, PatchAck, ()>,
}

pub struct Connection {
    /// This client's id (its patches carry it).
    client: u64,
    name: String,
    plan: ClientPort<Ipc, PlanQuery, (), [Point], PlanAnswer>,
    /// Created on the first patch: most clients never publish one.
    maps: Option<MapPorts>,
    status: Subscriber<Ipc, ServerStatus, ()>,
    /// The latest status seen.
    server: ServerStatus,
    wake_server: Notifier<Ipc>,
    /// The server notifies it when it has answered this client.
    woken: Listener<Ipc>,
    node: Node<Ipc>,
}

/// When a call gives up, and the timeout it was given (which its error reports).
#[derive(Debug, Clone, Copy)]
pub struct Deadline {
    pub at: Instant,
    pub timeout: Duration,
}

impl Deadline {
    pub fn after(timeout: Duration) -> Self {
        Self {
            at: Instant::now() + timeout,
            timeout,
        }
    }

    fn passed(&self) -> bool {
        Instant::now() >= self.at
    }
}

impl Connection {
    /// Connects to the server `name`, waiting until `deadline` for it to say it is up.
    pub fn open(name: &str, client: u64, deadline: Deadline) -> Result<Self, ClientError> {
        let no_server = || ClientError::NoServer {
            name: name.to_string(),
        };
        // Reaching a service that exists but is full is no sign the server is gone.
        let reach = |e: transport::IpcError| match e {
            e if e.is_full() => full(name, &e),
            transport::IpcError::Failed { .. } => no_server(),
            other => ClientError::Service(other),
        };
        let node = services::node(
            &format!("client-{}", std::process::id()),
            SignalHandlingMode::Disabled,
        )?;
        let status_service = services::status_service(&node, name, Access::Open).map_err(reach)?;
        // A server that died left its services; creating this node removed its ports. The
        // status's publisher names the server's process before the server has said a word.
        let Some(pid) = publisher_pid(&status_service) else {
            return Err(no_server());
        };
        let status = status_service
            .subscriber_builder()
            .create()
            .map_err(ipc_err("subscribe to the server's status"))
            .map_err(reach)?;
        // The server hands its status to new subscribers within a few milliseconds, once
        // the query it may be busy with is answered: a server that lives and says nothing
        // in time is busy (or stopped), not gone.
        let mut alive_at = Instant::now(); // publisher_pid has just seen it live
        let server = loop {
            if let Some(sample) = status
                .receive()
                .map_err(ipc_err("receive the server's status"))?
            {
                break *sample.payload();
            }
            // As a waiting call does: at most every LIVENESS_CHECK, not on every poll.
            if alive_at.elapsed() >= LIVENESS_CHECK {
                if !process_alive(pid) {
                    return Err(no_server());
                }
                alive_at = Instant::now();
            }
            if deadline.passed() {
                return Err(ClientError::Timeout {
                    name: name.to_string(),
                    pid,
                    waited: deadline.timeout,
                });
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        if !process_alive(server.pid) {
            return Err(no_server()); // the status a crashed server left
        }
        let plan = services::plan_service(&node, name, Access::Open)
            .and_then(|service| {
                service
                    .client_builder()
                    .create()
                    .map_err(ipc_err("create a plan client"))
            })
            .map_err(reach)?;
        let wake_server = services::wake_service(&node, name, Access::Open)
            .and_then(|service| {
                service
                    .notifier_builder()
                    .create()
                    .map_err(ipc_err("notify the server"))
            })
            .map_err(reach)?;
        let woken = services::client_wake_service(&node, name, client, Access::OpenOrCreate)?
            .listener_builder()
            .create()
            .map_err(ipc_err("listen for answers"))?;
        Ok(Self {
            client,
            name: name.to_string(),
            plan,
            maps: None,
            status,
            server,
            wake_server,
            woken,
            node,
        })
    }

    /// The newest status, checked to come from a live server: a dead server's last status
    /// stays in the service until a new one comes.
    pub fn status(&mut self) -> Result<ServerStatus, ClientError> {
        self.refresh_status()?;
        self.check_alive()?;
        Ok(self.server)
    }

    pub fn plan(&mut self, query: PlanQuery, deadline: Deadline) -> Result<Answer, ClientError> {
        let pending = self
            .plan
            .send_copy(query)
            .map_err(ipc_err("send a query"))?;
        self.wake_server
            .notify()
            .map_err(ipc_err("notify the server"))?;
        let spin_until = Instant::now() + SPIN;
        loop {
            if let Some(response) = pending.receive().map_err(ipc_err("receive an answer"))? {
                self.woken
                    .try_wait(|_| {})
                    .map_err(ipc_err("take wake-ups"))?;
                let header = *response.user_header();
                let payload = response.payload();
                if header.payload_len() != payload.len() {
                    return Err(ClientError::PathLength {
                        said: header.payload_len(),
                        sent: payload.len(),
                    });
                }
                return answer(header, payload, &self.server);
            }
            let now = Instant::now();
            if now < spin_until {
                std::thread::yield_now();
                continue;
            }
            self.check_server(deadline)?;
            self.wait_for_server(deadline)?;
        }
    }

    pub fn patch_map(
        &mut self,
        patch: MapPatch,
        cells: &[u8],
        deadline: Deadline,
    ) -> Result<ServerStatus, ClientError> {
        let expected = u64::from(patch.width) * u64::from(patch.height);
        if cells.len() as u64 != expected {
            return Err(ClientError::PatchSize {
                version: patch.version,
                cells: cells.len(),
                width: patch.width,
                height: patch.height,
            });
        }
        if self.maps.is_none() {
            // Subscribed before the first patch goes out, so that no ack is missed.
            let full = |e: transport::IpcError| match e {
                e if e.is_full() => full(&self.name, &e),
                other => ClientError::Service(other),
            };
            let acks = services::ack_service(&self.node, &self.name, Access::Open)
                .and_then(|service| {
                    service
                        .subscriber_builder()
                        .create()
                        .map_err(ipc_err("subscribe to map patch acks"))
                })
                .map_err(full)?;
            let patches = services::map_service(&self.node, &self.name, Access::Open)
                .and_then(|service| {
                    service
                        .publisher_builder()
                        .initial_max_slice_len(cells.len().max(1))
                        .allocation_strategy(AllocationStrategy::PowerOfTwo)
                        .backpressure_strategy(BackpressureStrategy::DiscardData)
                        .create()
                        .map_err(ipc_err("publish map patches"))
                })
                .map_err(full)?;
            self.maps = Some(MapPorts { patches, acks });
        }
        let maps = self.maps.as_ref().expect("created just now");
        let patch = MapPatch {
            publisher: self.client,
            ..patch
        };
        let mut sample = maps
            .patches
            .loan_slice_uninit(cells.len())
            .map_err(ipc_err("loan a map patch"))?;
        *sample.user_header_mut() = patch;
        let delivered = sample
            .write_from_slice(cells)
            .send()
            .map_err(ipc_err("send a map patch"))?;
        if delivered == 0 {
            return Err(ClientError::PatchQueueFull);
        }
        self.wake_server
            .notify()
            .map_err(ipc_err("notify the server"))?;
        loop {
            while let Some(ack) = self
                .maps
                .as_ref()
                .expect("created above")
                .acks
                .receive()
                .map_err(ipc_err("receive a map patch ack"))?
            {
                let ack = *ack.payload();
                if (ack.publisher, ack.version) != (self.client, patch.version) {
                    continue;
                }
                if ack.applied != 1 {
                    return Err(ClientError::PatchRefused {
                        version: patch.version,
                        reason: ack.reason().to_string(),
                    });
                }
                self.refresh_status()?;
                return Ok(self.server);
            }
            self.check_server(deadline)?;
            self.wait_for_server(deadline)?;
        }
    }

    /// Blocks until the server wakes this client (its answer or its ack is out), for at most
    /// the next liveness check or `deadline`.
    fn wait_for_server(&self, deadline: Deadline) -> Result<(), ClientError> {
        let wait = deadline
            .at
            .saturating_duration_since(Instant::now())
            .min(LIVENESS_CHECK);
        self.woken
            .timed_wait(|_| {}, wait)
            .map_err(ipc_err("wait for the server"))?;
        Ok(())
    }

    fn refresh_status(&mut self) -> Result<(), ClientError> {
        while let Some(sample) = self
            .status
            .receive()
            .map_err(ipc_err("receive the server's status"))?
        {
            self.server = *sample.payload();
        }
        Ok(())
    }

    /// Fails when the server died or `deadline` has passed.
    fn check_server(&mut self, deadline: Deadline) -> Result<(), ClientError> {
        self.refresh_status()?;
        self.check_alive()?;
        if deadline.passed() {
            return Err(ClientError::Timeout {
                name: self.name.clone(),
                pid: self.server.pid,
                waited: deadline.timeout,
            });
        }
        Ok(())
    }

    fn check_alive(&self) -> Result<(), ClientError> {
        if process_alive(self.server.pid) {
            Ok(())
        } else {
            Err(ClientError::ServerDied {
                name: self.name.clone(),
                pid: self.server.pid,
            })
        }
    }
}

/// The server `name` takes no more participants of the kind `error` says.
fn full(name: &str, error: &transport::IpcError) -> ClientError {
    ClientError::Full {
        name: name.to_string(),
        context: error.to_string(),
    }
}

/// The process of a live publisher of the server's status (the server's), if any.
fn publisher_pid(service: &services::StatusService) -> Option<u32> {
    let mut found = None;
    service.dynamic_config().list_publishers(|details| {
        let pid = details
            .node_id
            .pid::<Ipc>()
            .ok()
            .and_then(|pid| u32::try_from(pid.value()).ok());
        match pid {
            Some(pid) if process_alive(pid) => {
                found = Some(pid);
                CallbackProgression::Stop
            }
            _ => CallbackProgression::Continue,
        }
    });
    found
}

/// The answer from its header and payload, or the error it says; `server`'s frame places
/// the path's cells in metres.
fn answer(
    header: PlanAnswer,
    payload: &[Point],
    server: &ServerStatus,
) -> Result<Answer, ClientError> {
    match header.status()? {
        Status::Refused => return Err(ClientError::Refused(header.reason().to_string())),
        Status::Failed => return Err(ClientError::Failed(header.reason().to_string())),
        Status::OutOfTime => return Err(ClientError::OutOfTime(header.reason().to_string())),
        Status::Found | Status::NoPath => {}
    }
    let (cells, rest) = payload.split_at(header.points as usize);
    let (keys, samples) = rest.split_at(header.key_points as usize);
    let smooth = match header.smoothing()? {
        Smoothing::NotAsked => None,
        done => Some(Smooth {
            valid: done == Smoothing::Valid,
            key_points: keys.iter().map(|p| [p.x, p.y]).collect(),
            samples: samples
                .chunks_exact(2)
                .map(|pair| Sample {
                    x: pair[0].x,
                    y: pair[0].y,
                    heading: pair[1].x,
                    curvature: pair[1].y,
                })
                .collect(),
            length_m: header.smooth_length_m,
            min_clearance_m: header.min_clearance_m,
            peak_curvature: header.peak_curvature,
            tracking: (!header.tracking_max_m.is_nan()).then(|| {
                let time = header.time_to_goal_s;
                (header.tracking_max_m, (!time.is_nan()).then_some(time))
            }),
        }),
    };
    Ok(Answer {
        smooth,
        path: cells.iter().map(|p| [p.x as u32, p.y as u32]).collect(),
        frame: MapFrame {
            resolution: server.resolution,
            origin: server.origin,
            height: server.height,
            width: server.width,
        },
        status: header.status()?,
        map_version: header.map_version,
        cost: header.cost,
        cost_m: header.cost_m,
        length_m: header.length_m,
        optimal: header.optimal == 1,
        engine: header.engine()?,
        answered_by: header.answered_by()?,
        expansions: header.expansions,
        server_time: Duration::from_secs_f64(header.server_us.max(0.0) / 1e6),
    })
}
