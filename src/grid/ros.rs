//! ROS `map_server` maps: a YAML file of metadata and an image (PGM or
//! PNG), read as Nav2's loader (`nav2_map_server`, `map_io.cpp`) reads them.
//!
//! - The shade of a pixel is the mean of its colour channels over 255; in
//!   `trinary` mode an image with an alpha channel has the alpha averaged
//!   in as a fourth channel.
//! - The occupancy `p` is the shade when `negate`, else `1 − shade`.
//! - `trinary`: `p > occupied_thresh` is occupied (100), `p < free_thresh`
//!   free (0), anything between unknown (−1).
//! - `scale`: a pixel that is not fully opaque is unknown; otherwise as
//!   trinary, with the values between the thresholds scaled linearly to
//!   `rint((p − free) / (occupied − free) · 100)`.
//! - `raw`: `round(shade · 255)` itself when it is within 0..=100, else
//!   unknown.
//! - The image's top row is the map's highest `y`. Grid rows here are the
//!   image's rows (row 0 on top, north-up), so grid cell `(x, r)` is the
//!   map frame's cell `(x, height − 1 − r)`.
//!
//! A yaw other than 0 in `origin` is refused: the grid is axis-aligned.

pub use super::frame::MapFrame;
use super::image::{Image, ImageError};
use super::ros_yaml::{check_yaml_shape, describe, number};
pub use super::ros_yaml::{MAX_YAML_BYTES, MAX_YAML_DEPTH};

/// How pixels become occupancy values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RosMode {
    #[default]
    Trinary,
    Scale,
    Raw,
}

/// The YAML's metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMapInfo {
    /// The image's file name, relative to the YAML's folder.
    pub image: String,
    pub resolution_m: f64,
    /// The map frame's position of the lower-left pixel's corner, m.
    pub origin_x_m: f64,
    pub origin_y_m: f64,
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    pub mode: RosMode,
}

/// A loaded map: its metadata and a ROS occupancy value for every cell, in
/// grid order (row 0 is the image's top row).
#[derive(Debug, Clone, PartialEq)]
pub struct RosMap {
    pub info: RosMapInfo,
    pub width: u32,
    pub height: u32,
    pub occupancy: Vec<i8>,
}

/// Why a map could not be read: which part, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RosMapError {
    #[error("the map's YAML: {0}")]
    Yaml(String),
    #[error("the map's image: {0}")]
    Image(String),
    #[error("the map's image has {cells} pixels, more than the limit of {max_cells}")]
    TooLarge { cells: u64, max_cells: u64 },
}

/// Largest |origin| coordinate, m: 10 000 km, a quarter of the Earth's
/// circumference (beyond it a map frame is not a place).
pub const MAX_ORIGIN_M: f64 = 1.0e7;
/// Finest and coarsest resolution of a ROS map, m a cell.
pub const MIN_RESOLUTION_M: f64 = 1.0e-3;
pub const MAX_ROS_RESOLUTION_M: f64 = 1.0e4;
/// Widest and tallest ROS map, m (as wide as a georeferenced map may be).
pub const MAX_MAP_SPAN_M: f64 = super::geo::MAX_SPAN_M;

impl RosMapInfo {
    /// Reads and checks the YAML text.
    pub fn parse(text: &str) -> Result<Self, RosMapError> {
        let bad = |m: String| RosMapError::Yaml(m);
        check_yaml_shape(text).map_err(bad)?;
        let doc: serde_norway::Value =
            serde_norway::from_str(text).map_err(|e| bad(e.to_string()))?;
        let Some(map) = doc.as_mapping() else {
            return Err(bad(
                "it must be a mapping of keys (image, resolution, origin, …)".into(),
            ));
        };
        let field = |name: &str| map.get(name);
        let required =
            |name: &str| field(name).ok_or_else(|| bad(format!("missing field `{name}`")));
        let number_of = |name: &str| -> Result<f64, RosMapError> {
            number(required(name)?).ok_or_else(|| bad(format!("{name} must be a number")))
        };
        let image = required("image")?
            .as_str()
            .ok_or_else(|| bad("image must be a file name".into()))?
            .to_string();
        let resolution = number_of("resolution")?;
        if !(MIN_RESOLUTION_M..=MAX_ROS_RESOLUTION_M).contains(&resolution) {
            return Err(bad(format!(
                "resolution must be a number of metres within {MIN_RESOLUTION_M}..={MAX_ROS_RESOLUTION_M}, got {resolution}"
            )));
        }
        let origin: Vec<Option<f64>> = required("origin")?
            .as_sequence()
            .ok_or_else(|| bad("origin must be [x, y, yaw]".into()))?
            .iter()
            .map(number)
            .collect();
        let [Some(x), Some(yy), Some(yaw)] = origin[..] else {
            return Err(bad(format!(
                "origin must be [x, y, yaw], three numbers, got {} items",
                origin.len()
            )));
        };
        if !(x.abs() <= MAX_ORIGIN_M && yy.abs() <= MAX_ORIGIN_M && yaw.is_finite()) {
            return Err(bad(format!(
                "origin must hold finite numbers, x and y within ±{MAX_ORIGIN_M} m, got [{x}, {yy}, {yaw}]"
            )));
        }
        if yaw != 0.0 {
            return Err(bad(format!(
                "origin yaw {yaw} is not supported: the grid is axis-aligned; rotate the map \
                 image and give yaw 0"
            )));
        }
        let negate = match field("negate") {
            None => false,
            Some(v) => match (v.as_bool(), v.as_i64()) {
                (Some(b), _) => b,
                (_, Some(0)) => false,
                (_, Some(1)) => true,
                _ => {
                    return Err(bad(format!(
                        "negate must be 0, 1, true or false, got {}",
                        describe(v)
                    )))
                }
            },
        };
        let occupied_thresh = number_of("occupied_thresh")?;
        let free_thresh = number_of("free_thresh")?;
        for (name, v) in [
            ("occupied_thresh", occupied_thresh),
            ("free_thresh", free_thresh),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(bad(format!("{name} must be within 0..=1, got {v}")));
            }
        }
        if free_thresh >= occupied_thresh {
            return Err(bad(format!(
                "free_thresh ({free_thresh}) must be below occupied_thresh ({occupied_thresh})"
            )));
        }
        let mode = match field("mode") {
            None => RosMode::Trinary,
            Some(m) => match m.as_str() {
                Some("trinary") => RosMode::Trinary,
                Some("scale") => RosMode::Scale,
                Some("raw") => RosMode::Raw,
                _ => {
                    return Err(bad(format!(
                        "mode {} is not one of trinary, scale, raw",
                        describe(m)
                    )))
                }
            },
        };
        Ok(Self {
            image,
            resolution_m: resolution,
            origin_x_m: x,
            origin_y_m: yy,
            negate,
            occupied_thresh,
            free_thresh,
            mode,
        })
    }
}

/// Nav2's occupancy of one pixel.
pub fn occupancy_of(info: &RosMapInfo, pixel: &[u8]) -> i8 {
    let (colour, alpha) = match pixel.len() {
        1 => (&pixel[..1], None),
        2 => (&pixel[..1], Some(pixel[1])),
        3 => (pixel, None),
        _ => (&pixel[..3], Some(pixel[3])),
    };
    // A grey pixel stands for three equal channels.
    let mut sum = f64::from(colour.iter().map(|&c| u32::from(c)).sum::<u32>());
    let mut count = colour.len() as f64;
    if colour.len() == 1 {
        sum *= 3.0;
        count = 3.0;
    }
    if info.mode == RosMode::Trinary {
        if let Some(a) = alpha {
            sum += f64::from(a);
            count += 1.0;
        }
    }
    let shade = sum / count / 255.0;
    let p = if info.negate { shade } else { 1.0 - shade };
    let threshold = |p: f64| {
        if info.occupied_thresh < p {
            Some(100)
        } else if p < info.free_thresh {
            Some(0)
        } else {
            None
        }
    };
    match info.mode {
        RosMode::Trinary => threshold(p).unwrap_or(-1),
        RosMode::Scale if alpha.is_some_and(|a| a != 255) => -1,
        RosMode::Scale => threshold(p).unwrap_or_else(|| {
            ((p - info.free_thresh) / (info.occupied_thresh - info.free_thresh) * 100.0)
                .round_ties_even() as i8
        }),
        RosMode::Raw => {
            let v = (shade * 255.0).round();
            if (0.0..=100.0).contains(&v) {
                v as i8
            } else {
                -1
            }
        }
    }
}

impl RosMap {
    /// Reads a map from its YAML text and its image's bytes.
    pub fn load(yaml: &str, image: &[u8], max_cells: u64) -> Result<Self, RosMapError> {
        let info = RosMapInfo::parse(yaml)?;
        let img = Image::decode(image, max_cells).map_err(|e| match e {
            ImageError::Invalid(m) => RosMapError::Image(m),
            ImageError::TooLarge { cells, max_cells } => RosMapError::TooLarge { cells, max_cells },
        })?;
        for (side, pixels) in [("wide", img.width), ("tall", img.height)] {
            let span_m = f64::from(pixels) * info.resolution_m;
            if span_m > MAX_MAP_SPAN_M {
                return Err(RosMapError::Yaml(format!(
                    "at resolution {} m the {pixels}-pixel image is {span_m:.0} m {side}, \
                     more than the {MAX_MAP_SPAN_M} m a map may span",
                    info.resolution_m
                )));
            }
        }
        let mut occupancy = Vec::with_capacity(img.width as usize * img.height as usize);
        for y in 0..img.height {
            for x in 0..img.width {
                occupancy.push(occupancy_of(&info, img.pixel(x, y)));
            }
        }
        Ok(Self {
            info,
            width: img.width,
            height: img.height,
            occupancy,
        })
    }

    /// The map frame: ROS's, from the YAML's origin and resolution.
    pub fn frame(&self) -> MapFrame {
        MapFrame {
            resolution_m: self.info.resolution_m,
            origin_x_m: self.info.origin_x_m,
            origin_y_m: self.info.origin_y_m,
            height: self.height,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(mode: RosMode, negate: bool) -> RosMapInfo {
        RosMapInfo {
            image: "m.png".into(),
            resolution_m: 0.05,
            origin_x_m: 0.0,
            origin_y_m: 0.0,
            negate,
            occupied_thresh: 0.65,
            free_thresh: 0.25,
            mode,
        }
    }

    #[test]
    fn pixels_follow_nav2_by_hand() {
        let t = info(RosMode::Trinary, false);
        // map_saver's three values: 254 (p = 1 − 254/255 = 0.0039 < 0.25: free),
        // 0 (p = 1 > 0.65: occupied) and 205 (p = 1 − 205/255 = 0.19608, which
        // is below a free_thresh of 0.25: free, as in depot.yaml; the sandbox's
        // free_thresh of 0.196 leaves it unknown).
        assert_eq!(occupancy_of(&t, &[254]), 0);
        assert_eq!(occupancy_of(&t, &[0]), 100);
        assert_eq!(occupancy_of(&t, &[205]), 0);
        let sandbox = RosMapInfo {
            free_thresh: 0.196,
            ..t.clone()
        };
        // 1 − 205/255 = 0.19608 > 0.196: neither free nor occupied.
        assert_eq!(occupancy_of(&sandbox, &[205]), -1);
        // Negate: white is occupied. p = 254/255 = 0.996 > 0.65.
        assert_eq!(occupancy_of(&info(RosMode::Trinary, true), &[254]), 100);
        assert_eq!(occupancy_of(&info(RosMode::Trinary, true), &[0]), 0);
        // Colour: the mean of the channels, (255 + 0 + 0) / 3 = 85: p = 0.667 > 0.65.
        assert_eq!(occupancy_of(&t, &[255, 0, 0]), 100);
        // (255 + 255 + 0) / 3 = 170: p = 0.333, unknown.
        assert_eq!(occupancy_of(&t, &[255, 255, 0]), -1);
        // Trinary averages the alpha in: (255·3 + 0) / 4 = 191.25: p = 0.25: not < 0.25, unknown.
        assert_eq!(occupancy_of(&t, &[255, 255, 255, 0]), -1);
        // Fully opaque white is free.
        assert_eq!(occupancy_of(&t, &[255, 255, 255, 255]), 0);
        // Scale: p = 1 − 128/255 = 0.498: rint((0.498 − 0.25) / 0.4 · 100) = rint(62.0) = 62.
        let s = info(RosMode::Scale, false);
        assert_eq!(occupancy_of(&s, &[128]), 62);
        // p = 1 − 150/255 = 0.4118: (0.4118 − 0.25) / 0.4 · 100 = 40.44 → 40.
        assert_eq!(occupancy_of(&s, &[150, 150, 150, 255]), 40);
        // A pixel not fully opaque is unknown in scale mode, whatever its shade.
        assert_eq!(occupancy_of(&s, &[0, 0, 0, 254]), -1);
        assert_eq!(occupancy_of(&s, &[0]), 100);
        // Raw: the value itself, 0..=100, else unknown; negate does not apply.
        let raw = info(RosMode::Raw, false);
        assert_eq!(occupancy_of(&raw, &[0]), 0);
        assert_eq!(occupancy_of(&raw, &[57]), 57);
        assert_eq!(occupancy_of(&raw, &[100]), 100);
        assert_eq!(occupancy_of(&raw, &[101]), -1);
        assert_eq!(occupancy_of(&info(RosMode::Raw, true), &[57]), 57);
        // (30 + 60 + 90) / 3 = 60.
        assert_eq!(occupancy_of(&raw, &[30, 60, 90]), 60);
    }

    /// A PNG of the given colour type and pixels, written with the png crate.
    fn png(width: u32, height: u32, colour: png::ColorType, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut e = png::Encoder::new(&mut out, width, height);
            e.set_color(colour);
            e.set_depth(png::BitDepth::Eight);
            let mut w = e.write_header().unwrap();
            w.write_image_data(data).unwrap();
        }
        out
    }

    #[test]
    fn images_decode_and_rows_keep_the_image_order() {
        // 3 × 2 grey PGM, top row first.
        let pgm = b"P5\n# a comment\n3 2\n255\n\x00\xfe\xcd\xfe\xfe\x00";
        let img = Image::decode(pgm, 100).unwrap();
        assert_eq!((img.width, img.height, img.channels), (3, 2, 1));
        assert_eq!(img.data, [0, 254, 205, 254, 254, 0]);
        let plain = Image::decode(b"P2 3 2 15\n0 15 7 15 15 0\n", 100).unwrap();
        assert_eq!(plain.data, [0, 255, 119, 255, 255, 0]);
        // The same picture as an RGBA PNG.
        let rgba: Vec<u8> = [0u8, 254, 205, 254, 254, 0]
            .iter()
            .flat_map(|&v| [v, v, v, 255])
            .collect();
        let img = Image::decode(&png(3, 2, png::ColorType::Rgba, &rgba), 100).unwrap();
        assert_eq!((img.width, img.height, img.channels), (3, 2, 4));
        assert_eq!(img.pixel(2, 1), [0, 0, 0, 255]);
        let yaml = "image: m.png\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let map = RosMap::load(yaml, pgm, 100).unwrap();
        assert_eq!(map.occupancy, [100, 0, -1, 0, 0, 100]);
        // Grid row 1 (the image's bottom row) is the map frame's y index 0.
        let f = map.frame();
        assert_eq!(f.point_of(0, 1), (-0.75, 2.25));
        assert_eq!(f.point_of(2, 0), (0.25, 2.75));
        assert_eq!(f.cell_of(-0.75, 2.25), (0, 1));
        assert_eq!(f.cell_of(0.49, 2.99), (2, 0));
        assert_eq!(f.cell_of(-1.01, 2.0), (-1, 1));
        // Too many pixels, and not an image.
        assert!(matches!(
            Image::decode(pgm, 5),
            Err(ImageError::TooLarge { cells: 6, .. })
        ));
        assert!(Image::decode(b"GIF89a", 5).is_err());
    }

    #[test]
    fn the_yaml_is_checked() {
        let ok = "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: false\noccupied_thresh: 0.65\nfree_thresh: 0.25\nmode: scale\n";
        let i = RosMapInfo::parse(ok).unwrap();
        assert_eq!(
            (i.mode, i.negate, i.resolution_m),
            (RosMode::Scale, false, 0.05)
        );
        for (bad, says) in [
            (
                ok.replace("[0, 0, 0]", "[0, 0, 0.5]"),
                "yaw 0.5 is not supported",
            ),
            (
                ok.replace("[0, 0, 0]", "[0, 0]"),
                "origin must be [x, y, yaw]",
            ),
            (
                ok.replace("mode: scale", "mode: fancy"),
                "mode `fancy` is not",
            ),
            (
                ok.replace("0.05", "-1"),
                "resolution must be a number of metres within 0.001..=10000, got -1",
            ),
            (
                ok.replace("free_thresh: 0.25", "free_thresh: 0.7"),
                "must be below occupied_thresh",
            ),
            (
                ok.replace("negate: false", "negate: 2"),
                "negate must be 0, 1, true or false, got `2`",
            ),
            (ok.replace("image: m.pgm\n", ""), "missing field `image`"),
            (
                format!("{ok}x: [[[[[1]]]]]\n"),
                "line 8 nests deeper than the 4 levels",
            ),
            (
                format!("{ok}y: &a 1\nz: *a\n"),
                "line 8 has an anchor or alias (`&`)",
            ),
            (
                format!("{ok}# {}\n", "-".repeat(16_400)),
                "more than the 16384 a map file needs",
            ),
        ] {
            let e = RosMapInfo::parse(&bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }
}
