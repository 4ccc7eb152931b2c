//! How the node reaches ROS 2: a zenoh session as rmw_zenoh opens one (a peer or client of
//! a router, `rmw_zenohd` on a robot), with multicast scouting always off: the node finds
//! its peers at the endpoints it is given, so nothing leaves the hosts it names.

use zenoh::Config;

/// rmw_zenoh's router endpoint, where its sessions connect unless told otherwise.
pub const RMW_ZENOHD: &str = "tcp/127.0.0.1:7447";

/// Where a node listens unless told: this host, a port of the system's choosing.
const LOOPBACK_ANY_PORT: &str = "tcp/127.0.0.1:0";

/// The session's role and endpoints.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoints {
    /// `peer` (rmw_zenoh's nodes), `client` (only through a router) or `router` (the node
    /// is the router others connect to).
    pub mode: String,
    pub listen: Vec<String>,
    pub connect: Vec<String>,
}

impl Default for Endpoints {
    /// As an rmw_zenoh node: a peer that connects to the router on this host.
    fn default() -> Self {
        Self {
            mode: "peer".into(),
            listen: Vec::new(),
            connect: vec![RMW_ZENOHD.into()],
        }
    }
}

#[derive(Debug, thiserror::Error)]
#[error("zenoh setting {key} = {value}: {reason}")]
pub struct ConfigError {
    key: &'static str,
    value: String,
    reason: String,
}

impl Endpoints {
    /// The zenoh configuration of these endpoints.
    pub fn config(&self) -> Result<Config, ConfigError> {
        if !["peer", "client", "router"].contains(&self.mode.as_str()) {
            return Err(ConfigError {
                key: "mode",
                value: self.mode.clone(),
                reason: "peer, client or router".into(),
            });
        }
        let json = |list: &[String]| {
            let quoted: Vec<String> = list.iter().map(|e| format!("{e:?}")).collect();
            format!("[{}]", quoted.join(", "))
        };
        // With nowhere given, it listens on this host only (zenoh's own default is every
        // interface): peers here reach it, other hosts through the router it connects to.
        let listen = match self.listen.is_empty() {
            true => vec![LOOPBACK_ANY_PORT.to_string()],
            false => self.listen.clone(),
        };
        let mut config = Config::default();
        let settings = [
            ("mode", format!("{:?}", self.mode)),
            ("scouting/multicast/enabled", "false".into()),
            ("listen/endpoints", json(&listen)),
            ("connect/endpoints", json(&self.connect)),
        ];
        for (key, value) in settings {
            config.insert_json5(key, &value).map_err(|e| ConfigError {
                key,
                value: value.clone(),
                reason: e.to_string(),
            })?;
        }
        Ok(config)
    }
}
