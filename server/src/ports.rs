//! The server's ends of its services, and the clients' wake-ups.

use iceoryx2::active_request::ActiveRequest;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::server::Server;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use std::collections::HashMap;
use transport::ipc_err;
use twinstar_api::services::{self, Access};
use twinstar_api::{Ipc, IpcError, MapPatch, PatchAck, PlanAnswer, PlanQuery, Point, ServerStatus};

pub type PlanServer = Server<Ipc, PlanQuery, (), [Point], PlanAnswer>;
pub type Request = ActiveRequest<Ipc, PlanQuery, (), [Point], PlanAnswer>;

/// Path length an answer's publisher starts with (it grows on demand, so any path fits).
const INITIAL_PATH_LEN: usize = 1024;

pub struct ServicePorts {
    pub name: String,
    pub plan: PlanServer,
    pub maps: Subscriber<Ipc, [u8], MapPatch>,
    pub status: Publisher<Ipc, ServerStatus, ()>,
    acks: Publisher<Ipc, PatchAck, ()>,
    /// Notified by clients after each request and by map publishers after each patch.
    pub wake: Listener<Ipc>,
    /// Each client's wake-up, opened at its first answer; dropped once nobody listens.
    clients: HashMap<u64, Notifier<Ipc>>,
    // Last, so that the ports above close first.
    node: Node<Ipc>,
}

impl ServicePorts {
    /// Opens (or creates) the services of the server `name`. A second live server of the
    /// same name is refused by the plan service (it takes one server).
    pub fn open(name: &str) -> Result<Self, IpcError> {
        services::names::check(name)?;
        let node = services::node(
            &format!("server-{name}"),
            SignalHandlingMode::HandleTerminationRequests,
        )?;
        let access = Access::OpenOrCreate;
        let plan = services::plan_service(&node, name, access)?
            .server_builder()
            .initial_max_slice_len(INITIAL_PATH_LEN)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(ipc_err(format!(
                "serve `{name}` (is another server of that name running?)"
            )))?;
        Ok(Self {
            name: name.to_string(),
            plan,
            maps: services::map_service(&node, name, access)?
                .subscriber_builder()
                .create()
                .map_err(ipc_err("subscribe to map patches"))?,
            acks: services::ack_service(&node, name, access)?
                .publisher_builder()
                .create()
                .map_err(ipc_err("publish map patch acks"))?,
            status: services::status_service(&node, name, access)?
                .publisher_builder()
                .create()
                .map_err(ipc_err("publish the status"))?,
            wake: services::wake_service(&node, name, access)?
                .listener_builder()
                .create()
                .map_err(ipc_err("listen for requests"))?,
            clients: HashMap::new(),
            node,
        })
    }

    /// Publishes the status, which clients read to know the server is up.
    pub fn publish_status(&self, status: ServerStatus) -> Result<(), IpcError> {
        self.status
            .send_copy(status)
            .map_err(ipc_err("publish the status"))?;
        Ok(())
    }

    /// Tells a patch's publisher what became of it.
    pub fn acknowledge(&self, ack: &PatchAck) -> Result<(), IpcError> {
        self.acks
            .send_copy(*ack)
            .map_err(ipc_err("acknowledge a map patch"))?;
        Ok(())
    }

    /// Hands the status to subscribers that came since the last publication.
    pub fn greet_new_clients(&self) -> Result<(), IpcError> {
        self.status
            .update_connections()
            .map_err(ipc_err("update the status's subscribers"))
    }

    /// Wakes the client `client` (it waits for its answer). A client that is gone is
    /// forgotten.
    pub fn wake_client(&mut self, client: u64) {
        if !self.clients.contains_key(&client) {
            match self.open_client(client) {
                Ok(notifier) => {
                    self.clients.insert(client, notifier);
                }
                Err(e) => {
                    tracing::debug!(client, %e, "cannot wake a client");
                    return;
                }
            }
        }
        let notified = self.clients[&client].notify();
        if !matches!(notified, Ok(n) if n > 0) {
            self.clients.remove(&client);
        }
    }

    fn open_client(&self, client: u64) -> Result<Notifier<Ipc>, IpcError> {
        services::client_wake_service(&self.node, &self.name, client, Access::Open)?
            .notifier_builder()
            .create()
            .map_err(ipc_err("notify a client"))
    }
}

/// Answers `request` with `header` and its payload `points` (the sections the header counts).
pub fn respond(request: &Request, header: PlanAnswer, points: &[Point]) -> Result<(), IpcError> {
    debug_assert_eq!(header.payload_len(), points.len());
    let mut response = request
        .loan_slice_uninit(points.len())
        .map_err(ipc_err("loan an answer"))?;
    *response.user_header_mut() = header;
    let response = response.write_from_fn(|i| points[i]);
    response.send().map_err(ipc_err("send an answer"))?;
    Ok(())
}
