//! Serving queries to other programs: `twinstar serve --name NAME` behind the services of
//! `twinstar-api`. One thread runs everything: the planner's loop takes requests from the
//! service as pairs come free ([`Feed`]) and sleeps on the workers' and the clients'
//! wake-ups at once; between queries the server applies map patches.
//!
//! A hop through a second thread would cost a wake-up (some 10 us, half of the service's
//! latency budget) on every request, and iceoryx2's ports of this flavour stay in the thread
//! that made them, so the request side cannot live apart from the answers.

mod patches;
mod ports;
mod requests;
mod served_map;
mod smoothed;

use coordinator::Serve;
use coordinator::feed::{Feed, Next};
use iceoryx2::port::listener::Listener;
use maps::rosmap::MapFrame;
use planner::Settings;
use planner::planning_map::MapSpec;
use planner::{PlanError, PlanOutcome};
use ports::{Request, ServicePorts, respond};
use search::Grid;
use search::costs::CostLayer;
pub use served_map::ServedMap;
use smoothed::SmoothJob;
use std::collections::{HashMap, VecDeque};
use std::time::{Duration, Instant};
use twinstar_api::{Ipc, IpcError, PlanAnswer, Point, ServerStatus, Status};

/// How often the server hands its status to clients that subscribed since (they wait for
/// it to know the server is up).
const GREET_PERIOD: Duration = Duration::from_millis(20);

/// What the server plans with besides its planner.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    pub name: String,
    /// The engine and heuristic of queries that do not choose, and the most time one query
    /// may take, its search and smoothing (`--max-planning-time`; a query may ask for less).
    pub defaults: Settings,
    /// Pairs of the planner's group (0 in process), for the status.
    pub pairs: u32,
    /// How its planner's map is made from the obstacles of an occupancy map, at the start
    /// and around every patch: grown by the robot's radius when it plans for a robot
    /// (queries may then ask for smooth paths), weighted by the inflation's costs when it has
    /// costs. On a costmap, planned on as it is, it gives smoothing its robot.
    pub spec: MapSpec,
}

/// What the server did, for its last log line.
#[derive(Debug, Clone, Copy, Default)]
pub struct Served {
    pub answered: u64,
    pub patches_applied: u64,
    pub patches_refused: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error(transparent)]
    Service(#[from] IpcError),
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error(transparent)]
    Inflation(costmap::InflationError),
}

/// Serves `planner`, whose map is `map`'s planning map, lying at `frame`, until Ctrl-C or
/// SIGTERM (then `Ok`) or until the planner fails; every request taken is answered, a failure
/// with its reason. A patch rebuilds only the part of the map it reaches, here and in the
/// planner.
pub fn serve(
    planner: &mut dyn Serve,
    mut map: ServedMap,
    frame: MapFrame,
    options: &ServeOptions,
) -> Result<Served, ServeError> {
    let mut ports = ServicePorts::open(&options.name)?;
    let mut status = ServerStatus {
        map_version: 0,
        patches_applied: 0,
        resolution: frame.resolution,
        origin: frame.origin,
        robot_radius: options.spec.robot.map_or(0.0, |robot| robot.radius),
        cost_weight: map.planning.weight.unwrap_or(0.0),
        max_planning_time: (options.defaults.time_limit).map_or(0.0, |limit| limit.as_secs_f64()),
        pid: std::process::id(),
        width: map.obstacles.width(),
        height: map.obstacles.height(),
        pairs: options.pairs,
    };
    ports.publish_status(status)?;
    tracing::info!(name = options.name, "serving");
    let mut served = Served::default();
    let mut waiting = VecDeque::new();
    loop {
        let mut feed = ServiceFeed {
            ports: &mut ports,
            waiting: &mut waiting,
            frame: &frame,
            obstacles: &map.obstacles,
            unknown: map.unknown.as_deref(),
            costs: map.planning.costs.as_ref(),
            options,
            map_version: status.map_version,
            in_flight: HashMap::new(),
            next_ticket: 0,
            greeted: Instant::now(),
            answered: 0,
            broken: None,
        };
        let result = planner.serve(&mut feed);
        served.answered += feed.answered;
        let broken = feed.broken.take();
        match result {
            Ok(()) => {}
            Err(PlanError::Interrupted) => {
                feed.fail_all("the server is stopping");
                return Ok(served);
            }
            Err(e) => {
                feed.fail_all(&format!("the planner failed: {e}"));
                return Err(e.into());
            }
        }
        if let Some(e) = broken {
            return Err(e.into());
        }
        let taken = patches::take(&mut ports, &mut map, &mut status)?;
        served.patches_applied += taken.applied;
        served.patches_refused += taken.refused;
        if let Some(rect) = taken.changed {
            let changed = (map.rebuild(&options.spec, rect)).map_err(ServeError::Inflation)?;
            let planning = &map.planning;
            planner.update_map(&planning.grid, planning.costs.as_ref(), changed)?;
        }
        ports.publish_status(status)?;
        for ack in &taken.acks {
            ports.acknowledge(ack)?;
            // A patch's publisher is a client, waiting on its own wake-up.
            ports.wake_client(ack.publisher);
        }
    }
}

/// A request being answered.
struct InFlight {
    request: Request,
    client: u64,
    taken: Instant,
    /// The query's time limit ([`planner::PlanRequest::time_limit`]): its smoothing keeps
    /// to it as well.
    time_limit: Option<Duration>,
    smooth: Option<SmoothJob>,
}

/// The service as the planner's feed, for one map version.
struct ServiceFeed<'a> {
    ports: &'a mut ServicePorts,
    /// Requests taken from the service and not yet planned, oldest first. iceoryx2 hands
    /// a server its requests client by client in a fixed order, so a busy client could keep
    /// the others waiting; taking every waiting request before planning the next one serves
    /// them in the order they came (up to requests that came together), and each client's
    /// in the order it sent them.
    waiting: &'a mut VecDeque<Request>,
    frame: &'a MapFrame,
    /// The map the robot's body must clear (the planner's is grown by its radius).
    obstacles: &'a Grid,
    /// Which of its cells are of unknown occupancy, when the map says.
    unknown: Option<&'a [bool]>,
    /// The traversal costs the planner weighs, which smooth paths keep to.
    costs: Option<&'a CostLayer>,
    options: &'a ServeOptions,
    map_version: u64,
    in_flight: HashMap<usize, InFlight>,
    next_ticket: usize,
    greeted: Instant,
    answered: u64,
    /// A failure of the service itself, seen where it could not be returned.
    broken: Option<IpcError>,
}

impl ServiceFeed<'_> {
    /// Sends `header` and `points` to the client of `request` and wakes it. A client that is
    /// gone is no error of the server's.
    fn send(&mut self, request: &Request, client: u64, header: PlanAnswer, points: &[Point]) {
        match respond(request, header, points) {
            Ok(()) => self.answered += 1,
            Err(e) => tracing::debug!(client, %e, "an answer did not go out"),
        }
        self.ports.wake_client(client);
    }

    /// Answers every request in flight or waiting with a failure.
    fn fail_all(&mut self, reason: &str) {
        let header = PlanAnswer::refusal(Status::Failed, self.map_version, reason);
        for (_, job) in std::mem::take(&mut self.in_flight) {
            self.send(&job.request, job.client, header, &[]);
        }
        while let Some(request) = self.waiting.pop_front() {
            let client = request.payload().client;
            self.send(&request, client, header, &[]);
        }
    }

    fn receive(&mut self) -> Result<Next, IpcError> {
        if self.greeted.elapsed() >= GREET_PERIOD {
            self.ports.greet_new_clients()?;
            self.greeted = Instant::now();
        }
        while let Some(request) = self
            .ports
            .plan
            .receive()
            .map_err(transport::ipc_err("receive a request"))?
        {
            self.waiting.push_back(request);
        }
        if patches::waiting(self.ports)? {
            return Ok(Next::Pause);
        }
        loop {
            let Some(request) = self.waiting.pop_front() else {
                return Ok(Next::Empty);
            };
            if !request.is_connected() {
                continue; // its client is gone
            }
            let query = *request.payload();
            let asked =
                requests::request(&query, self.frame, self.options.defaults).and_then(|plan| {
                    Ok((
                        plan,
                        smoothed::job(&query, self.options.spec.robot.as_ref())?,
                    ))
                });
            match asked {
                Ok((plan, smooth)) => {
                    let ticket = self.next_ticket;
                    self.next_ticket += 1;
                    let taken = Instant::now();
                    let job = InFlight {
                        request,
                        client: query.client,
                        taken,
                        time_limit: plan.time_limit,
                        smooth,
                    };
                    self.in_flight.insert(ticket, job);
                    return Ok(Next::Request(ticket, plan));
                }
                Err(reason) => {
                    let header = PlanAnswer::refusal(Status::Refused, self.map_version, &reason);
                    self.send(&request, query.client, header, &[]);
                }
            }
        }
    }
}

impl Feed for ServiceFeed<'_> {
    fn next(&mut self) -> Next {
        if self.broken.is_some() {
            return Next::Pause;
        }
        self.receive().unwrap_or_else(|e| {
            self.broken = Some(e);
            Next::Pause
        })
    }

    fn answer(&mut self, ticket: usize, answer: Result<PlanOutcome, PlanError>) {
        let Some(job) = self.in_flight.remove(&ticket) else {
            tracing::error!(ticket, "an answer for no request");
            return;
        };
        // A start or goal the planner cannot use is refused saying what closes it.
        let query = job.request.payload();
        let metres = query.units() == Ok(twinstar_api::Units::Metres);
        let ends = planner::ends::Ends {
            obstacles: self.obstacles,
            unknown: self.unknown,
            robot_radius: self.options.spec.robot.map(|robot| robot.radius),
            metres: [metres.then_some(query.start), metres.then_some(query.goal)],
        };
        let (mut header, cells) =
            requests::answer(&answer, self.map_version, self.frame.resolution, &ends);
        let mut points: Vec<Point> = cells.iter().copied().map(requests::point).collect();
        header.points = points.len() as u32;
        if let Some(smooth) = &job.smooth
            && !cells.is_empty()
        {
            let map = smoothed::Map {
                obstacles: self.obstacles,
                costs: self.costs,
                frame: self.frame,
            };
            let deadline = planner::deadline_after(job.taken, job.time_limit);
            if !smoothed::smooth_into(&mut header, &mut points, &map, cells, smooth, deadline) {
                let limit = job.time_limit.unwrap_or_default();
                let late = PlanError::OutOfTime { limit }.to_string() + " (while smoothing)";
                header = PlanAnswer::refusal(Status::OutOfTime, self.map_version, &late);
                points.clear();
            }
        }
        header.server_us = job.taken.elapsed().as_secs_f64() * 1e6;
        self.send(&job.request, job.client, header, &points);
    }

    fn ready(&self) -> bool {
        !self.waiting.is_empty()
            || self.ports.plan.has_requests().unwrap_or(true)
            || self.ports.maps.has_samples().unwrap_or(true)
    }

    fn listener(&self) -> Option<&Listener<Ipc>> {
        Some(&self.ports.wake)
    }

    /// Each client waits for its own answer: a long search takes turns with the others.
    fn takes_turns(&self) -> bool {
        true
    }
}
