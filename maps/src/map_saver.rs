//! Writes a grid as map_saver does (trinary): a YAML description beside a binary PGM, free
//! cells 254, occupied 0, so that any ROS tool and twinstar's own reader take it.

use crate::error::WriteError;
use crate::rosmap::MapFrame;
use search::Grid;
use std::path::Path;

/// map_saver's gray levels.
const FREE: u8 = 254;
const OCCUPIED: u8 = 0;

/// Writes `grid` in `frame` as `yaml` and, beside it, the PGM it names (the YAML's stem).
pub fn write_ros_map(grid: &Grid, frame: &MapFrame, yaml: &Path) -> Result<(), WriteError> {
    let image = yaml.with_extension("pgm");
    let image_name = image
        .file_name()
        .expect("a file name with its extension replaced")
        .to_string_lossy();
    let mut pgm = format!("P5\n{} {}\n255\n", grid.width(), grid.height()).into_bytes();
    for y in 0..grid.height() {
        pgm.extend((0..grid.width()).map(|x| {
            if grid.is_passable(search::Cell::new(x, y)) {
                FREE
            } else {
                OCCUPIED
            }
        }));
    }
    let [x, y, yaw] = frame.origin;
    let text = format!(
        "image: {image_name}\nmode: trinary\nresolution: {}\norigin: [{x}, {y}, {yaw}]\n\
         negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n",
        frame.resolution
    );
    write_both([(&image, &pgm), (yaml, text.as_bytes())])
}

/// Writes both files or neither: each goes to a temporary file beside it first, and is
/// renamed into place once both are written; on a failure what was written is removed
/// (an image without its YAML is no map).
fn write_both(files: [(&Path, &[u8]); 2]) -> Result<(), WriteError> {
    let error = |path: &Path| {
        let path = path.to_path_buf();
        move |source| WriteError { path, source }
    };
    let temporary = |path: &Path| {
        let mut name = path.as_os_str().to_owned();
        name.push(format!(".tmp{}", std::process::id()));
        std::path::PathBuf::from(name)
    };
    let temporaries = files.map(|(path, _)| temporary(path));
    let clean = |paths: &[&Path]| {
        for path in paths {
            let _ = std::fs::remove_file(path);
        }
    };
    for ((path, bytes), temporary) in files.iter().zip(&temporaries) {
        if let Err(e) = std::fs::write(temporary, bytes) {
            clean(&[&temporaries[0], &temporaries[1]]);
            return Err(error(path)(e));
        }
    }
    let [(image, _), (yaml, _)] = files;
    if let Err(e) = std::fs::rename(&temporaries[0], image) {
        clean(&[&temporaries[0], &temporaries[1]]);
        return Err(error(image)(e));
    }
    if let Err(e) = std::fs::rename(&temporaries[1], yaml) {
        clean(&[image, &temporaries[1]]);
        return Err(error(yaml)(e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosmap::{Unknown, read_ros_map};
    use search::Cell;

    #[test]
    fn a_written_map_reads_back_as_it_was() {
        let mut grid = Grid::new(5, 3).unwrap();
        grid.set_passable(Cell::new(1, 0), false);
        grid.set_passable(Cell::new(4, 2), false);
        let frame = MapFrame {
            origin: [-1.5, 2.0, 0.25],
            ..MapFrame::at_origin(&grid, 0.05)
        };
        let dir = tempfile::tempdir().unwrap();
        let yaml = dir.path().join("saved.yaml");
        write_ros_map(&grid, &frame, &yaml).unwrap();
        let read = read_ros_map(&yaml, Unknown::Blocked).unwrap();
        assert_eq!(read.grid.terrain_codes(), grid.terrain_codes());
        assert_eq!(read.frame, frame);
    }
}
