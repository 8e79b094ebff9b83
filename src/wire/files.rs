//! Maps read from files, as the command line reads them: a MovingAI `.map`,
//! an Esri ASCII bathymetry (`.asc`), or a ROS `map_server` YAML with the
//! image it names beside it. The result is the grid form a request would
//! carry; a ROS image goes in as its bytes, not as base64.

use std::path::Path;

use super::grid::{BathymetryInput, GridInput, RosMapInput};
use crate::grid::ros::RosMapInfo;

/// The grid form of the map file at `path` (by its extension: `.asc`,
/// `.yaml`/`.yml`, anything else MovingAI). `min_depth_m` and
/// `resolution_m` are a bathymetry's.
pub fn read_map(
    path: &Path,
    min_depth_m: f64,
    resolution_m: Option<f64>,
) -> Result<GridInput, String> {
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    match extension {
        "asc" => Ok(GridInput {
            bathymetry: Some(BathymetryInput {
                esri_ascii: read_text(path)?,
                min_depth_m,
                resolution_m,
            }),
            ..GridInput::default()
        }),
        "yaml" | "yml" => {
            let yaml = read_text(path)?;
            let info = RosMapInfo::parse(&yaml).map_err(|e| format!("{}: {e}", path.display()))?;
            let image = path.parent().unwrap_or(Path::new(".")).join(&info.image);
            let bytes = std::fs::read(&image)
                .map_err(|e| format!("cannot read {}: {e}", image.display()))?;
            Ok(GridInput {
                ros_map: Some(RosMapInput {
                    yaml,
                    image_base64: String::new(),
                    image: Some(bytes),
                    occupied_threshold: None,
                    unknown_is_free: None,
                }),
                ..GridInput::default()
            })
        }
        _ => Ok(GridInput {
            movingai: Some(read_text(path)?),
            ..GridInput::default()
        }),
    }
}

/// A file's text, with its path in the error.
pub fn read_text(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}
