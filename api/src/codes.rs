//! The codes of the service's payloads. Each travels as a `u32` and is read through its enum
//! here: the bytes come from another process, and an unknown code is refused, never cast.

/// A code on the wire that is none of its kind's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("unknown {kind} code {code}")]
pub struct UnknownCode {
    pub kind: &'static str,
    pub code: u32,
}

/// An enum that travels as a `u32` code: `code`, `from_code` (which refuses unknown codes),
/// `name`, `Display`, and `ALL` and `KIND` (for the layout table other languages are checked
/// against). The service's codes and the process group's (`shared::messages`) are made by it.
#[macro_export]
macro_rules! code_enum {
    ($(#[$meta:meta])* pub enum $name:ident as $kind:literal {
        $($(#[$vmeta:meta])* $variant:ident = $code:literal, $text:literal;)+
    }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name {
            $($(#[$vmeta])* $variant,)+
        }

        impl $name {
            pub const ALL: &[$name] = &[$($name::$variant,)+];
            pub const KIND: &str = $kind;

            pub const fn code(self) -> u32 {
                match self {
                    $(Self::$variant => $code,)+
                }
            }

            pub fn from_code(code: u32) -> Result<Self, $crate::UnknownCode> {
                match code {
                    $($code => Ok(Self::$variant),)+
                    _ => Err($crate::UnknownCode { kind: $kind, code }),
                }
            }

            pub const fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $text,)+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

code_enum! {
    /// What the query's start and goal are given in.
    pub enum Units as "units" {
        /// Cells: column and row, (0, 0) the top left; the values must be whole numbers.
        Cells = 0, "cells";
        /// Metres in the map frame (the cell containing the point).
        Metres = 1, "metres";
    }
}

code_enum! {
    /// The search engine a query asks for.
    pub enum EngineChoice as "engine" {
        /// The one the server was started with.
        Server = 0, "server";
        Astar = 1, "astar";
        Jps = 2, "jps";
        JpsPlus = 3, "jps+";
    }
}

code_enum! {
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

code_enum! {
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
    }
}

code_enum! {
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

code_enum! {
    /// What a map patch's cell bytes mean.
    pub enum CellState as "cell" {
        Free = 0, "free";
        Blocked = 1, "blocked";
    }
}

code_enum! {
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

code_enum! {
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
