//! The coordinator's link to its tracker process, started the first time a path is to be
//! smoothed and replaced when it dies: its services (created once, with the terrain in their
//! history) and which tracker process has said it is up.

use super::GroupPlanner;
use super::error::GroupError;
use super::pairs::{MAX_TRACKER_DEATHS, STARTUP_TIMEOUT};
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::AllocationStrategy;
use search::costs::CostLayer;
use search::{Cell, Grid, NodeId};
use shared::*;
use smoothing::pipeline::Outcome;
use smoothing::robot::Robot;
use std::sync::Arc;
use std::time::Instant;

/// The tracker's services, and the process that answers on them.
pub struct Tracker {
    requests: Sender<[NodeId], TrackRequest>,
    results: Subscriber<Ipc, [u8], TrackResult>,
    /// The terrain, sent once per map version: a tracker gets it from the service's history.
    terrain: Sender<[u8], MapHeader>,
    /// The map version of the terrain sent.
    terrain_version: u64,
    /// The process that said it is up; it is the tracker while it runs.
    greeted: Option<u32>,
    next_request: u64,
}

impl Tracker {
    /// Publishes the terrain of `obstacles`, and the `costs` paths on it keep to, the map of
    /// `version` (a running tracker takes it at its next request, a new one from the
    /// history).
    fn share_terrain(
        &mut self,
        obstacles: &Grid,
        costs: Option<&CostLayer>,
        version: u64,
    ) -> Result<(), IpcError> {
        let header = MapHeader {
            width: obstacles.width(),
            height: obstacles.height(),
            // The tracker prepares no search.
            engine: search::Engine::Astar.code(),
            version,
            // The tracker reads the payload's costs (it needs no factors).
            weighted: u32::from(costs.is_some()),
            ..MapHeader::default()
        };
        let mut payload = obstacles.terrain_codes();
        if let Some(costs) = costs {
            payload.extend_from_slice(costs.cells());
        }
        self.terrain.publish_slice(header, &payload)?;
        self.terrain_version = version;
        Ok(())
    }

    /// Asks the tracker to leave (a request for query 0).
    pub fn shut_down(&self) -> Result<(), IpcError> {
        self.requests
            .send_slice(TrackRequest::default(), &[])
            .map(|_| ())
    }
}

impl GroupPlanner {
    /// Has the tracker process smooth `path` (and simulate the robot when `track` is set),
    /// starting a tracker first when none is up. A path on which trackers keep dying fails
    /// the group.
    pub(super) fn smooth_in_tracker(
        &mut self,
        obstacles: &Grid,
        path: &[Cell],
        robot: &Robot,
        track: bool,
        costs: Option<&CostLayer>,
    ) -> Result<Outcome, GroupError> {
        let nodes: Vec<NodeId> = path.iter().map(|&c| obstacles.node(c)).collect();
        // The link is taken out while it is used, so that the waits can supervise the
        // whole group.
        let mut link = self.tracker.take();
        let tracker = match &mut link {
            Some(tracker) => tracker,
            None => link.insert(self.tracker_services(obstacles, costs)?),
        };
        // Costs change only with the map's version: they are shared with its terrain.
        if tracker.terrain_version != self.map_version {
            tracker.share_terrain(obstacles, costs, self.map_version)?;
        }
        let result = self.smooth_with(tracker, &nodes, robot, track);
        self.tracker = link;
        result
    }

    fn smooth_with(
        &mut self,
        tracker: &mut Tracker,
        nodes: &[NodeId],
        robot: &Robot,
        track: bool,
    ) -> Result<Outcome, GroupError> {
        for _ in 0..MAX_TRACKER_DEATHS {
            if !self.tracker_is_up(tracker) && !self.start_tracker(tracker)? {
                continue;
            }
            if let Some(outcome) = self.track_once(tracker, nodes, robot, track)? {
                return Ok(outcome);
            }
        }
        Err(GroupError::TrackerKeepsDying(MAX_TRACKER_DEATHS))
    }

    fn tracker_is_up(&self, tracker: &Tracker) -> bool {
        tracker.greeted.is_some() && tracker.greeted == self.children.tracker_pid()
    }

    /// Starts a tracker process and waits until it is up; false when it died first.
    fn start_tracker(&mut self, tracker: &mut Tracker) -> Result<bool, GroupError> {
        self.children.spawn_tracker()?;
        // The tracker says it is up with an empty result for query 0.
        let deadline = Instant::now() + STARTUP_TIMEOUT;
        loop {
            if tracker
                .results
                .receive()
                .map_err(ipc_err("receive a track result"))?
                .is_some_and(|r| r.user_header().query == 0)
            {
                break;
            }
            if Instant::now() > deadline {
                return Err(GroupError::StartupTimeout(STARTUP_TIMEOUT));
            }
            self.sleep(None)?;
            if self.children.tracker_pid().is_none() {
                return Ok(false);
            }
        }
        // Hands the terrain's history to the tracker that has just connected.
        tracker.terrain.update_connections()?;
        tracker.terrain.wake()?;
        tracker.greeted = self.children.tracker_pid();
        Ok(true)
    }

    /// The tracker's services, with the terrain already sent (into the service's history).
    fn tracker_services(
        &self,
        obstacles: &Grid,
        costs: Option<&CostLayer>,
    ) -> Result<Tracker, GroupError> {
        let access = Access::Create { pairs: 1 };
        let node = &self.node;
        let wake = wake_service(node, names::TRACKER_WAKE, access)?;
        let notifier = || {
            wake.notifier_builder()
                .create()
                .map_err(ipc_err("notify the tracker"))
        };
        let terrain = Sender::new(
            terrain_service(node, access)?
                .publisher_builder()
                // The terrain, and the costs when there are any.
                .initial_max_slice_len(2 * obstacles.width() as usize * obstacles.height() as usize)
                .create()
                .map_err(ipc_err("publish the terrain"))?,
            vec![notifier()?],
            "the terrain",
        );
        let requests = Sender::new(
            track_request_service(node, access)?
                .publisher_builder()
                .initial_max_slice_len(1 << 12)
                .allocation_strategy(AllocationStrategy::PowerOfTwo)
                .create()
                .map_err(ipc_err("publish track requests"))?,
            vec![notifier()?],
            "a track request",
        );
        let results = track_result_service(node, access)?
            .subscriber_builder()
            .create()
            .map_err(ipc_err("subscribe to track results"))?;
        let mut tracker = Tracker {
            requests,
            results,
            terrain,
            terrain_version: self.map_version,
            greeted: None,
            next_request: 0,
        };
        tracker.share_terrain(obstacles, costs, self.map_version)?;
        Ok(tracker)
    }

    /// Sends one request to the running tracker and waits for its answer; `None` when the
    /// tracker died first.
    fn track_once(
        &mut self,
        tracker: &mut Tracker,
        nodes: &[NodeId],
        robot: &Robot,
        track: bool,
    ) -> Result<Option<Outcome>, GroupError> {
        tracker.next_request += 1;
        let query = tracker.next_request;
        let request = TrackRequest {
            query,
            robot: RobotOnWire(*robot),
            track: u32::from(track),
            reserved: 0,
            map_version: tracker.terrain_version,
        };
        tracker.requests.send_slice(request, nodes)?;
        loop {
            self.sleep(None)?;
            if !self.tracker_is_up(tracker) {
                return Ok(None);
            }
            while let Some(result) = tracker
                .results
                .receive()
                .map_err(ipc_err("receive a track result"))?
            {
                let header = *result.user_header();
                if header.query != query {
                    continue;
                }
                let text = String::from_utf8_lossy(result.payload());
                if header.ok != 1 {
                    return Err(GroupError::TrackerRejected(text.into_owned()));
                }
                return serde_json::from_str(&text)
                    .map(Some)
                    .map_err(|e| GroupError::TrackerAnswer(Arc::new(e)));
            }
        }
    }
}
