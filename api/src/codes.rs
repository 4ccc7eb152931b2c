//! The codes of the service's payloads. Each travels as a `u32` and is read through its enum
//! here: the bytes come from another process, and an unknown code is refused, never cast.

transport::code_enum! {
    /// What the query's start and goal are given in.
    pub enum Units as "units" {
        /// Cells: column and row, (0, 0) the top left; the values must be whole numbers.
        Cells = 0, "cells";
        /// Metres in the map frame (the cell containing the point).
        Metres = 1, "metres";
    }
}

transport::code_enum! {
    /// The search engine a query asks for.
    pub enum EngineChoice as "engine" {
        /// The one the server was started with.
        Server = 0, "server";
        Astar = 1, "astar";
        Jps = 2, "jps";
        JpsPlus = 3, "jps+";
        /// Weighted jump point search (what `jps` and `jps+` run on a map with costs).
        Jpsw = 4, "jpsw";
    }
}

transport::code_enum! {
    /// The heuristic a query asks for.
    pub enum HeuristicChoice as "heuristic" {
        /// The one the server was started with.
        Server = 0, "server";
        Octile = 1, "octile";
        Euclidean = 2, "euclidean";
        Chebyshev = 3, "chebyshev";
        Manhattan = 4, "manhattan";
        Zero = 5, "zero";
    }
}

transport::code_enum! {
    /// How an answer came out.
    pub enum Status as "status" {
        /// A path; `cost` is its cost in cells (its length, unless the server weighs traversal
        /// costs).
        Found = 1, "found";
        /// The goal cannot be reached from the start on this map version.
        NoPath = 2, "no path";
        /// The query was refused; `reason` says why (a cell off the map or blocked, a bad
        /// code, a value out of range).
        Refused = 3, "refused";
        /// The server could not answer (its process group failed); `reason` says why.
        Failed = 4, "failed";
        /// The query ran past its time limit: the server's `--max-planning-time`, or the
        /// query's own ([`crate::PlanQuery::max_planning_time`]); `reason` gives the limit.
        OutOfTime = 5, "out of time";
    }
}

transport::code_enum! {
    /// Who searched.
    pub enum Answerer as "answered by" {
        /// Nobody: the query was refused or failed.
        Nobody = 0, "nobody";
        /// The server's one-process planner.
        InProcess = 1, "in process";
        /// The group's coordinator, with its own search.
        Coordinator = 2, "coordinator";
        /// A forward/backward pair of the group.
        Pair = 3, "pair";
    }
}

transport::code_enum! {
    /// What a map patch's cell bytes mean ([`PatchKind::Cells`]).
    pub enum CellState as "cell" {
        Free = 0, "free";
        Blocked = 1, "blocked";
    }
}

transport::code_enum! {
    /// What a map patch carries.
    pub enum PatchKind as "patch kind" {
        /// A [`CellState`] a cell.
        Cells = 0, "cells";
        /// A nav2 costmap value a cell (0 to 252 a cost the moves weigh, 253 inscribed and
        /// 254 lethal closed to the robot's centre, 255 unknown as the server's `--unknown`
        /// says), for a server on a costmap.
        Costs = 1, "costs";
    }
}

transport::code_enum! {
    /// What a query asks beyond the grid path.
    pub enum SmoothChoice as "smooth" {
        /// The grid path alone.
        None = 0, "none";
        /// The smooth path the robot can follow: key points joined by curvature-continuous
        /// corners.
        Smooth = 1, "smooth";
        /// The smooth path, and the robot simulated following it.
        Track = 2, "track";
    }
}

transport::code_enum! {
    /// What became of the smoothing an answer carries.
    pub enum Smoothing as "smoothing" {
        /// Not asked for, or no path to smooth.
        NotAsked = 0, "not asked";
        /// Curvature-continuous, within the robot's curvature limit, collision free.
        Valid = 1, "valid";
        /// A smooth path that breaks one of those (its samples are still sent).
        Invalid = 2, "invalid";
    }
}
