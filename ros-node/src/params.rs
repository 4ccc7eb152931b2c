//! The node's parameters from a nav2 params file, so that a user changes one launch line:
//! `planner_server: ros__parameters:` keys that apply (`expected_planner_frequency`,
//! `planner_plugins`, and under the plugin `tolerance` and `allow_unknown`) and twinstar's
//! own beside them under the plugin (`engine`, `pairs`, `cost_weight`, `robot_radius`,
//! `smoothing`, `max_planning_time`). Keys that mean something to another planner are reported, not
//! obeyed: the caller prints them.

use search::Engine;
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// What the params file says the planner is.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeParams {
    /// The plugin name goals may ask for (`planner_id`); an empty id means this one.
    pub planner_id: String,
    /// How often bt_navigator asks: a plan slower than its period is reported.
    pub expected_planner_frequency: f64,
    /// Metres from the goal a path may end when the goal itself cannot be reached.
    pub tolerance: f64,
    pub allow_unknown: bool,
    pub engine: Option<Engine>,
    /// Pairs of the process group; 0 plans in the node's own process.
    pub pairs: u32,
    /// Expansions the group's coordinator spends on a goal itself before a pair may take it
    /// (twinstar's `--inline`; 0 sends every goal to a pair); `None` keeps twinstar's.
    pub inline: Option<u64>,
    /// How much a costmap's costs weigh against length (twinstar's `--cost-weight`).
    pub cost_weight: f64,
    pub robot_radius: Option<f64>,
    /// Send the smooth path for the robot (its samples, each facing along it) instead of the
    /// grid path; needs `robot_radius`.
    pub smoothing: bool,
    /// The most a goal may take before it fails with TIMEOUT, seconds.
    pub max_planning_time: f64,
}

impl Default for NodeParams {
    /// nav2's defaults (planner_server's and NavFn's), twinstar's for the rest.
    fn default() -> Self {
        Self {
            planner_id: "GridBased".into(),
            expected_planner_frequency: 1.0,
            tolerance: 0.5,
            allow_unknown: true,
            engine: None,
            pairs: 0,
            inline: None,
            cost_weight: 2.0,
            robot_radius: None,
            smoothing: false,
            max_planning_time: 5.0,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    #[error("{path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a nav2 params file: {message}")]
    Yaml { path: String, message: String },
    #[error("{path}: {key} is {value}: {expected}")]
    Value {
        path: String,
        key: String,
        value: String,
        expected: &'static str,
    },
}

#[derive(Deserialize)]
struct ParamsFile {
    planner_server: Option<Section>,
}

#[derive(Deserialize)]
struct Section {
    #[serde(rename = "ros__parameters")]
    parameters: BTreeMap<String, Value>,
}

/// planner_server's keys that a planner in its place has nothing to do with (ROS's own and
/// the server's bookkeeping): taken without a word.
const ROS_KEYS: [&str; 4] = [
    "use_sim_time",
    "costmap_update_timeout",
    "service_introspection_mode",
    "introspection_mode",
];

/// Keys NavFn, Smac or Theta* read under a plugin that mean nothing here.
const OTHER_PLANNERS: &str = "a key of another planner: twinstar plans optimal paths on the map's own \
                              resolution, so it is not used";

/// Reads the params file at `path`; the warnings name each key read but not obeyed.
pub fn read_params(path: &Path) -> Result<(NodeParams, Vec<String>), ParamsError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ParamsError::Read {
        path: shown.clone(),
        source,
    })?;
    parse_params(&text, &shown)
}

/// [`read_params`] on the file's text; `path` names it in errors.
pub fn parse_params(text: &str, path: &str) -> Result<(NodeParams, Vec<String>), ParamsError> {
    let file: ParamsFile = serde_saphyr::from_str(text).map_err(|e| ParamsError::Yaml {
        path: path.into(),
        message: e.to_string(),
    })?;
    let mut params = NodeParams::default();
    let mut warnings = Vec::new();
    let Some(section) = file.planner_server else {
        warnings.push(format!(
            "{path}: no `planner_server: ros__parameters:`, so nav2's defaults"
        ));
        return Ok((params, warnings));
    };
    let keys = section.parameters;
    let bad = |key: &str, value: &Value, expected| ParamsError::Value {
        path: path.into(),
        key: key.into(),
        value: value.to_string(),
        expected,
    };
    let mut plugin = None;
    for (key, value) in &keys {
        match key.as_str() {
            "expected_planner_frequency" => {
                params.expected_planner_frequency =
                    positive(value).ok_or_else(|| bad(key, value, "a frequency in Hz above 0"))?;
            }
            "planner_plugins" => {
                let names = value.as_array().filter(|names| names.len() == 1);
                let name = names.and_then(|names| names[0].as_str());
                let name = name.ok_or_else(|| {
                    bad(key, value, "one plugin name: twinstar is the one planner")
                })?;
                params.planner_id = name.into();
                plugin = Some(name.to_owned());
            }
            key if ROS_KEYS.contains(&key) => {}
            _ if value.is_object() => {} // a plugin's section, read below
            _ => warnings.push(format!("{path}: planner_server's `{key}` is not used")),
        }
    }
    let name = plugin.unwrap_or_else(|| params.planner_id.clone());
    if let Some(section) = keys.get(&name) {
        let section = section
            .as_object()
            .ok_or_else(|| bad(&name, section, "the plugin's keys"))?;
        for (key, value) in section {
            let full = format!("{name}.{key}");
            let unused = read_plugin_key(&mut params, key, value)
                .map_err(|expected| bad(&full, value, expected))?;
            if let Some(why) = unused {
                warnings.push(format!("{path}: `{full}` is {why}"));
            }
        }
    }
    if params.smoothing && params.robot_radius.is_none() {
        return Err(bad(
            &format!("{name}.smoothing"),
            &Value::Bool(true),
            "true only with robot_radius: the robot the path is smoothed for",
        ));
    }
    if let Some(inline) = params.inline
        && params.pairs == 0
    {
        return Err(bad(
            &format!("{name}.inline"),
            &Value::from(inline),
            "a budget only with pairs 1 or more: the node's own process plans every goal alone",
        ));
    }
    Ok((params, warnings))
}

/// Takes one of the plugin's keys; `Ok(Some(why))` for one read but not obeyed.
fn read_plugin_key(
    params: &mut NodeParams,
    key: &str,
    value: &Value,
) -> Result<Option<&'static str>, &'static str> {
    match key {
        "plugin" => return Ok(None), // whatever it names, twinstar answers in its place
        "tolerance" => {
            params.tolerance = value
                .as_f64()
                .filter(|t| t.is_finite() && *t >= 0.0)
                .ok_or("metres, 0 or more")?;
        }
        "allow_unknown" => params.allow_unknown = value.as_bool().ok_or("true or false")?,
        "engine" => {
            let name = value.as_str().ok_or("an engine's name")?;
            params.engine = Some(Engine::from_name(name).ok_or("astar, jps, jps+ or jpsw")?);
        }
        "pairs" => {
            params.pairs = value
                .as_u64()
                .and_then(|p| u32::try_from(p).ok())
                .filter(|&p| p <= 8)
                .ok_or("0 (in the node's process) to 8 pairs")?;
        }
        "inline" => params.inline = Some(value.as_u64().ok_or("expansions, 0 or more")?),
        "cost_weight" => {
            params.cost_weight = value
                .as_f64()
                .filter(|w| w.is_finite() && (0.0..=100.0).contains(w))
                .ok_or("0 to 100")?;
        }
        "robot_radius" => {
            params.robot_radius = Some(positive(value).ok_or("metres above 0")?);
        }
        "max_planning_time" => {
            params.max_planning_time = positive(value).ok_or("seconds above 0")?;
        }
        "smoothing" => params.smoothing = value.as_bool().ok_or("true or false")?,
        "use_astar"
        | "use_final_approach_orientation"
        | "downsample_costmap"
        | "downsampling_factor"
        | "smooth_path"
        | "how_many_corners"
        | "w_euc_cost"
        | "w_traversal_cost"
        | "angle_quantization_bins"
        | "analytic_expansion_ratio"
        | "max_iterations"
        | "max_on_approach_iterations"
        | "motion_model_for_search"
        | "cost_travel_multiplier"
        | "minimum_turning_radius"
        | "smoother" => {
            return Ok(Some(OTHER_PLANNERS));
        }
        _ => return Ok(Some("not a key twinstar knows")),
    }
    Ok(None)
}

fn positive(value: &Value) -> Option<f64> {
    value.as_f64().filter(|v| v.is_finite() && *v > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// nav2_bringup's planner_server section, with twinstar's keys added.
    const NAV2_PARAMS: &str = r#"
bt_navigator:
  ros__parameters:
    global_frame: map
planner_server:
  ros__parameters:
    expected_planner_frequency: 20.0
    use_sim_time: True
    planner_plugins: ["GridBased"]
    GridBased:
      plugin: "nav2_navfn_planner::NavfnPlanner"
      tolerance: 0.25
      use_astar: false
      allow_unknown: false
      engine: jpsw
      pairs: 1
      inline: 16
      cost_weight: 3.5
      max_planning_time: 0.5
"#;

    #[test]
    fn nav2s_keys_and_twinstars_are_read() {
        let (params, warnings) = parse_params(NAV2_PARAMS, "nav2_params.yaml").unwrap();
        assert_eq!(
            params,
            NodeParams {
                planner_id: "GridBased".into(),
                expected_planner_frequency: 20.0,
                tolerance: 0.25,
                allow_unknown: false,
                engine: Some(Engine::Jpsw),
                pairs: 1,
                inline: Some(16),
                cost_weight: 3.5,
                robot_radius: None,
                smoothing: false,
                max_planning_time: 0.5,
            }
        );
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].contains("`GridBased.use_astar` is a key of another planner"));
    }

    #[test]
    fn bad_values_name_their_key() {
        let refusal = |text: &str| parse_params(text, "p.yaml").unwrap_err().to_string();
        let error = refusal(&NAV2_PARAMS.replace("tolerance: 0.25", "tolerance: -1"));
        assert_eq!(
            error,
            "p.yaml: GridBased.tolerance is -1: metres, 0 or more"
        );
        let error = refusal(&NAV2_PARAMS.replace("[\"GridBased\"]", "[\"A\", \"B\"]"));
        assert!(error.contains("planner_plugins"), "{error}");
        let text = NAV2_PARAMS.replace("pairs: 1", "pairs: 1\n      smoothing: true");
        let error = refusal(&text);
        assert!(error.contains("GridBased.smoothing is true"), "{error}");
        let text = text.replace("pairs: 1", "pairs: 1\n      robot_radius: 0.2");
        assert!(parse_params(&text, "p.yaml").unwrap().0.smoothing);
        // A coordinator's budget without a group is refused, and so is a budget below 0.
        let error = refusal(&NAV2_PARAMS.replace("pairs: 1", "pairs: 0"));
        assert!(error.contains("GridBased.inline is 16"), "{error}");
        let error = refusal(&NAV2_PARAMS.replace("inline: 16", "inline: -1"));
        assert!(error.contains("GridBased.inline is -1"), "{error}");
        let error = parse_params("planner_server: [", "p.yaml").unwrap_err();
        assert!(matches!(error, ParamsError::Yaml { .. }), "{error}");
    }
}
