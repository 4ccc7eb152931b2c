//! The process group's iceoryx2 services: their names, their payload types and their quality
//! of service, defined once here so that the coordinator, which creates every service, and
//! the workers, which open them, always agree.
//!
//! All files of a group carry the group's prefix, so two groups on one host never see each
//! other's services and a group's leftovers (after a crash) can be told apart.

pub mod messages;

use crate::grid::NodeId;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe;
use iceoryx2::service::port_factory::{event, publish_subscribe as pubsub_factory};
pub use messages::*;
use std::fmt::Debug;

/// The iceoryx2 service flavour: shared memory between processes.
pub type Ipc = iceoryx2::service::ipc::Service;
pub type IpcNode = Node<Ipc>;
pub type MapService = pubsub_factory::PortFactory<Ipc, [u8], MapHeader>;
pub type CommandService = pubsub_factory::PortFactory<Ipc, Command, ()>;
pub type ClosedService = pubsub_factory::PortFactory<Ipc, [ClosedNode], BatchHeader>;
pub type ReportService = pubsub_factory::PortFactory<Ipc, Report, ()>;
pub type HalfService = pubsub_factory::PortFactory<Ipc, [NodeId], HalfHeader>;
pub type WakeService = event::PortFactory<Ipc>;
pub type TerrainService = pubsub_factory::PortFactory<Ipc, [u8], MapHeader>;
pub type TrackRequestService = pubsub_factory::PortFactory<Ipc, [NodeId], TrackRequest>;
pub type TrackResultService = pubsub_factory::PortFactory<Ipc, [u8], TrackResult>;

/// Batches a subscriber can hold before the sender has to wait (and drain its own input).
pub const CLOSED_BUFFER: usize = 64;
/// Commands a worker can have pending.
const COMMAND_BUFFER: usize = 16;
/// Reports the coordinator can have pending per worker. Older ones are overwritten, which
/// is safe: the stopping rule only ever gets more conservative with fewer reports.
const REPORT_BUFFER: usize = 256;
/// Extra ports on every service, for tools and fault-injection tests.
const SPARE_PORTS: usize = 2;

/// A failed iceoryx2 operation, with what was being done.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{context}: {message}")]
pub struct IpcError {
    pub context: String,
    pub message: String,
}

impl IpcError {
    pub fn new(context: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            context: context.into(),
            message: message.into(),
        }
    }
}

/// Maps an iceoryx2 error into an [`IpcError`] that says what was being done.
pub fn ipc_err<E: Debug>(context: impl Into<String>) -> impl FnOnce(E) -> IpcError {
    move |e| IpcError::new(context, format!("{e:?}"))
}

/// A process group's identity: lowercase letters and digits, short enough for file names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GroupId(String);

impl GroupId {
    /// A fresh id, unique on this host: the coordinator's pid and a random part.
    pub fn fresh() -> Self {
        Self(format!(
            "{:x}x{:08x}",
            std::process::id(),
            rand::random::<u32>()
        ))
    }

    /// Parses an id given on a command line.
    pub fn parse(text: &str) -> Result<Self, String> {
        let valid = !text.is_empty()
            && text.len() <= 32
            && text
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit());
        if valid {
            Ok(Self(text.to_string()))
        } else {
            Err(format!(
                "`{text}` is not a group id (1-32 lowercase letters and digits)"
            ))
        }
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The coordinator pid of a group, from the name of one of its files (`None` when the
    /// name is not a group file).
    pub fn coordinator_of_file(name: &str) -> Option<u32> {
        let rest = name.strip_prefix("iox2_ts")?;
        let (pid, _) = rest.split_once('x')?;
        u32::from_str_radix(pid, 16).ok()
    }

    /// The prefix of every file the group's iceoryx2 resources use.
    pub fn file_prefix(&self) -> String {
        format!("iox2_ts{}_", self.0)
    }

    /// iceoryx2 configuration for this group: the defaults (no config file is read, so no
    /// host-wide file changes a group's behaviour) with the group's prefix.
    pub fn config(&self) -> Result<Config, IpcError> {
        let mut config = Config::default();
        config.global.prefix =
            FileName::new(self.file_prefix().as_bytes()).map_err(ipc_err("group file prefix"))?;
        let root = root_dir();
        config.global.set_root_path(
            &iceoryx2::prelude::Path::new(root.to_string_lossy().as_bytes())
                .map_err(ipc_err("iceoryx2 root folder"))?,
        );
        Ok(config)
    }

    /// A node of this group (one per process).
    pub fn node(&self, name: &str) -> Result<IpcNode, IpcError> {
        let config = self.config()?;
        let name = NodeName::new(name).map_err(ipc_err("node name"))?;
        NodeBuilder::new()
            .name(&name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
            .create::<Ipc>()
            .map_err(ipc_err("create iceoryx2 node"))
    }
}

/// iceoryx2's folder for node and service files, one per user (`/tmp/iceoryx2-<uid>/`): the
/// shared default would belong to whichever user ran first and lock every other user out.
/// Every file in it and every shared-memory segment is created readable and writable by its
/// owner only.
pub fn root_dir() -> std::path::PathBuf {
    // SAFETY: geteuid has no preconditions and cannot fail.
    let uid = unsafe { libc::geteuid() };
    std::path::PathBuf::from(format!("/tmp/iceoryx2-{uid}/"))
}

/// Removes every iceoryx2 file whose name `doomed` accepts, in shared memory and in the root
/// folder with its node and service folders (and node folders left empty by it); returns
/// how many files went.
pub fn remove_group_files(doomed: impl Fn(&str) -> bool) -> usize {
    sweep(std::path::Path::new("/dev/shm"), 1, &doomed) + sweep(&root_dir(), 3, &doomed)
}

fn sweep(dir: &std::path::Path, depth: u32, doomed: &dyn Fn(&str) -> bool) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for path in entries.flatten().map(|e| e.path()) {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        if name.as_deref().is_some_and(doomed) {
            removed += usize::from(std::fs::remove_file(&path).is_ok());
        } else if depth > 1 && path.is_dir() {
            let inside = sweep(&path, depth - 1, doomed);
            removed += inside;
            // A node's folder is empty once its files are gone.
            if inside > 0 && std::fs::read_dir(&path).is_ok_and(|mut d| d.next().is_none()) {
                let _ = std::fs::remove_dir(&path);
            }
        }
    }
    removed
}

/// Removes the group's last files when dropped: iceoryx2 keeps one small persistent segment
/// per prefix (a node counter), which would otherwise outlive every group, and a worker
/// killed in the middle of its start can leave node files iceoryx2 does not recognise as a
/// dead node. Must be dropped after every process of the group has left; the coordinator
/// holds it as its last field.
#[derive(Debug)]
pub struct GroupFiles {
    config: Config,
    prefix: String,
}

impl GroupFiles {
    pub fn new(group: &GroupId) -> Result<Self, IpcError> {
        Ok(Self {
            config: group.config()?,
            prefix: group.file_prefix(),
        })
    }

    /// Takes group and other permissions off the group's shared-memory files. iceoryx2
    /// creates every segment owner-only except its node-counter segment (`global_mgmt`),
    /// which it makes world-writable; the coordinator calls this right after its node
    /// exists, before any worker starts.
    pub fn make_private(&self) -> std::io::Result<()> {
        use std::os::unix::fs::PermissionsExt;
        for entry in std::fs::read_dir("/dev/shm")?.flatten() {
            if !entry
                .file_name()
                .to_string_lossy()
                .starts_with(&self.prefix)
            {
                continue;
            }
            let mode = entry.metadata()?.permissions().mode();
            if mode & 0o077 != 0 {
                std::fs::set_permissions(
                    entry.path(),
                    std::fs::Permissions::from_mode(mode & 0o700),
                )?;
            }
        }
        Ok(())
    }
}

impl Drop for GroupFiles {
    fn drop(&mut self) {
        // SAFETY: the owner guarantees that no process of the group is left (the function's
        // precondition: nothing else uses this prefix, and the prefix is the group's own).
        if let Err(e) =
            unsafe { iceoryx2::testing::remove_global_mgmt_segment::<Ipc>(&self.config) }
        {
            tracing::warn!(?e, "could not remove the group's management segment");
        }
        // Whatever a worker killed half-way through its start left (its node was never
        // complete enough for iceoryx2's dead-node cleanup to find).
        let left = remove_group_files(|name| name.starts_with(&self.prefix));
        if left > 0 {
            tracing::debug!(left, "removed files the group's dead workers left");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_files_name_their_coordinator() {
        let group = GroupId::fresh();
        let file = format!("{}abc.data", group.file_prefix());
        assert_eq!(
            GroupId::coordinator_of_file(&file),
            Some(std::process::id())
        );
        assert_eq!(GroupId::coordinator_of_file("iox2_other"), None);
        assert_eq!(GroupId::coordinator_of_file("iox2_tszzzx1_a"), None);
    }
}

impl std::fmt::Display for GroupId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Whether to create a service with its quality of service (the coordinator) or open the
/// existing one (the workers).
#[derive(Debug, Clone, Copy)]
pub enum Access {
    Create { pairs: usize },
    Open,
}

fn service_name(path: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(&format!("twinstar/{path}")).map_err(ipc_err(format!("service name {path}")))
}

/// Service names of one group. Names need not carry the group: the file prefix separates
/// groups already.
pub mod names {
    use super::Side;

    pub const MAP: &str = "map";
    pub const REPORTS: &str = "reports";
    pub const HALVES: &str = "halves";
    pub const COORDINATOR_WAKE: &str = "coordinator/wake";
    pub const TERRAIN: &str = "tracker/terrain";
    pub const TRACK_REQUESTS: &str = "tracker/requests";
    pub const TRACK_RESULTS: &str = "tracker/results";
    pub const TRACKER_WAKE: &str = "tracker/wake";

    pub fn commands(pair: u32) -> String {
        format!("pair/{pair}/commands")
    }

    pub fn closed(pair: u32, side: Side) -> String {
        format!("pair/{pair}/{}/closed", side.name())
    }

    pub fn wake(pair: u32, side: Side) -> String {
        format!("pair/{pair}/{}/wake", side.name())
    }
}

/// Quality of service of a publish-subscribe service, set by the coordinator that creates it
/// (the workers open it as it is). Every service gets [`SPARE_PORTS`] more ports than it needs.
struct Qos {
    /// Overwrite the oldest sample when a subscriber's buffer is full (else the send fails).
    overwrite: bool,
    buffer: usize,
    history: usize,
    publishers: usize,
    subscribers: usize,
}

impl Qos {
    fn apply<P: Debug + IceoryxSend + ?Sized, H: Debug + ZeroCopySend>(
        self,
        builder: publish_subscribe::Builder<P, H, Ipc>,
    ) -> publish_subscribe::Builder<P, H, Ipc> {
        builder
            .enable_safe_overflow(self.overwrite)
            .subscriber_max_buffer_size(self.buffer.max(1))
            .history_size(self.history)
            .max_publishers(self.publishers + SPARE_PORTS)
            .max_subscribers(self.subscribers + SPARE_PORTS)
            // Every port's node, and the coordinator's, which creates the service.
            .max_nodes(self.publishers + self.subscribers + 1 + SPARE_PORTS)
    }
}

/// The map: one sample, kept in history for every worker that connects.
pub fn map_service(node: &IpcNode, access: Access) -> Result<MapService, IpcError> {
    let builder = node
        .service_builder(&service_name(names::MAP)?)
        .publish_subscribe::<[u8]>()
        .user_header::<MapHeader>();
    match access {
        Access::Create { pairs } => Qos {
            overwrite: true,
            buffer: 1,
            history: 1,
            publishers: 1,
            subscribers: 2 * pairs,
        }
        .apply(builder)
        .subscriber_max_borrowed_samples(1)
        .create()
        .map_err(ipc_err("create the map service")),
        Access::Open => builder.open().map_err(ipc_err("open the map service")),
    }
}

/// Commands from the coordinator to one pair.
pub fn command_service(
    node: &IpcNode,
    pair: u32,
    access: Access,
) -> Result<CommandService, IpcError> {
    let name = names::commands(pair);
    let builder = node
        .service_builder(&service_name(&name)?)
        .publish_subscribe::<Command>();
    match access {
        Access::Create { .. } => Qos {
            overwrite: false,
            buffer: COMMAND_BUFFER,
            history: 0,
            publishers: 1,
            subscribers: 2,
        }
        .apply(builder)
        .create()
        .map_err(ipc_err(format!("create {name}"))),
        Access::Open => builder.open().map_err(ipc_err(format!("open {name}"))),
    }
}

/// The closed-set stream of one side of one pair. Never overwrites: a lost batch would make
/// the stopping rule unsound, so a full buffer makes the sender wait and retry.
pub fn closed_service(
    node: &IpcNode,
    pair: u32,
    side: Side,
    access: Access,
) -> Result<ClosedService, IpcError> {
    let name = names::closed(pair, side);
    let builder = node
        .service_builder(&service_name(&name)?)
        .publish_subscribe::<[ClosedNode]>()
        .user_header::<BatchHeader>();
    match access {
        Access::Create { .. } => Qos {
            overwrite: false,
            buffer: CLOSED_BUFFER,
            history: 0,
            publishers: 1,
            subscribers: 1,
        }
        .apply(builder)
        .create()
        .map_err(ipc_err(format!("create {name}"))),
        Access::Open => builder.open().map_err(ipc_err(format!("open {name}"))),
    }
}

/// Frontier reports from every worker to the coordinator.
pub fn report_service(node: &IpcNode, access: Access) -> Result<ReportService, IpcError> {
    let builder = node
        .service_builder(&service_name(names::REPORTS)?)
        .publish_subscribe::<Report>();
    match access {
        Access::Create { pairs } => Qos {
            overwrite: true,
            buffer: REPORT_BUFFER,
            history: 0,
            publishers: 2 * pairs,
            subscribers: 1,
        }
        .apply(builder)
        .create()
        .map_err(ipc_err("create the report service")),
        Access::Open => builder.open().map_err(ipc_err("open the report service")),
    }
}

/// Half paths from the workers to the coordinator.
pub fn half_service(node: &IpcNode, access: Access) -> Result<HalfService, IpcError> {
    let builder = node
        .service_builder(&service_name(names::HALVES)?)
        .publish_subscribe::<[NodeId]>()
        .user_header::<HalfHeader>();
    match access {
        Access::Create { pairs } => Qos {
            overwrite: false,
            buffer: COMMAND_BUFFER,
            history: 0,
            publishers: 2 * pairs,
            subscribers: 1,
        }
        .apply(builder)
        .create()
        .map_err(ipc_err("create the half-path service")),
        Access::Open => builder
            .open()
            .map_err(ipc_err("open the half-path service")),
    }
}

/// The map's terrain for the tracker (which needs obstacles, not moves), shared once.
pub fn terrain_service(node: &IpcNode, access: Access) -> Result<TerrainService, IpcError> {
    let builder = node
        .service_builder(&service_name(names::TERRAIN)?)
        .publish_subscribe::<[u8]>()
        .user_header::<MapHeader>();
    match access {
        Access::Create { .. } => Qos {
            overwrite: true,
            buffer: 1,
            history: 1,
            publishers: 1,
            subscribers: 1,
        }
        .apply(builder)
        .subscriber_max_borrowed_samples(1)
        .create()
        .map_err(ipc_err("create the terrain service")),
        Access::Open => builder.open().map_err(ipc_err("open the terrain service")),
    }
}

/// Paths to smooth, from the coordinator to the tracker.
pub fn track_request_service(
    node: &IpcNode,
    access: Access,
) -> Result<TrackRequestService, IpcError> {
    let builder = node
        .service_builder(&service_name(names::TRACK_REQUESTS)?)
        .publish_subscribe::<[NodeId]>()
        .user_header::<TrackRequest>();
    match access {
        Access::Create { .. } => Qos {
            overwrite: false,
            buffer: COMMAND_BUFFER,
            history: 0,
            publishers: 1,
            subscribers: 1,
        }
        .apply(builder)
        .create()
        .map_err(ipc_err("create the track request service")),
        Access::Open => builder
            .open()
            .map_err(ipc_err("open the track request service")),
    }
}

/// Smoothed and tracked paths, from the tracker to the coordinator.
pub fn track_result_service(
    node: &IpcNode,
    access: Access,
) -> Result<TrackResultService, IpcError> {
    let builder = node
        .service_builder(&service_name(names::TRACK_RESULTS)?)
        .publish_subscribe::<[u8]>()
        .user_header::<TrackResult>();
    match access {
        Access::Create { .. } => Qos {
            overwrite: false,
            buffer: COMMAND_BUFFER,
            history: 0,
            publishers: 1,
            subscribers: 1,
        }
        .apply(builder)
        .create()
        .map_err(ipc_err("create the track result service")),
        Access::Open => builder
            .open()
            .map_err(ipc_err("open the track result service")),
    }
}

/// The event a process sleeps on. Every message is followed by a notification of its
/// receiver, so that a process with nothing to do blocks instead of polling.
pub fn wake_service(node: &IpcNode, name: &str, access: Access) -> Result<WakeService, IpcError> {
    let builder = node.service_builder(&service_name(name)?).event();
    match access {
        Access::Create { pairs } => builder
            .max_listeners(1 + SPARE_PORTS)
            .max_notifiers(2 * pairs + 1 + SPARE_PORTS)
            .max_nodes(2 * pairs + 1 + SPARE_PORTS)
            .create()
            .map_err(ipc_err(format!("create {name}"))),
        Access::Open => builder.open().map_err(ipc_err(format!("open {name}"))),
    }
}

/// Removes every pending notification (a WaitSet wakes again at once while any is left).
pub fn drain(listener: &Listener<Ipc>) -> Result<(), IpcError> {
    listener
        .try_wait(|_| {})
        .map(|_| ())
        .map_err(ipc_err("drain notifications"))
}

/// Wakes the receiver of a message just sent.
pub fn wake(notifier: &Notifier<Ipc>) -> Result<(), IpcError> {
    notifier
        .notify()
        .map(|_| ())
        .map_err(ipc_err("notify a process of the group"))
}

/// Asks the kernel for SIGTERM when the parent dies (with iceoryx2's handler installed, that
/// is a termination request), then checks that the parent is still `parent`: it may have died
/// before the request. False when it has.
pub fn die_with_parent(parent: u32) -> bool {
    // SAFETY: prctl with PR_SET_PDEATHSIG takes a signal number and no pointers.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
    }
    parent_alive(parent)
}

/// Whether this process's parent is still `parent`.
pub fn parent_alive(parent: u32) -> bool {
    // SAFETY: getppid has no preconditions.
    let ppid = unsafe { libc::getppid() };
    ppid as u32 == parent
}
