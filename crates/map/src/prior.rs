//! An a priori map: a building plan (or any earlier map) as ROS's
//! `map_server` (nav2) stores it, a YAML file naming a greyscale image,
//! read back so that the world model can be fused with it and the scans
//! registered against it.
//!
//! The YAML is map_server's flat mapping: `image` (a path relative to the
//! YAML's folder, or absolute), `resolution` (metres a pixel), `origin`
//! (`[x, y, yaw]`: the world pose of the image's lower-left corner),
//! `negate` (0 or 1), `occupied_thresh`, `free_thresh` and `mode`
//! (`trinary`, the default, `scale` or `raw`). Each pixel's occupancy is
//! map_server's: `(255 − p) / 255` (`p / 255` with `negate: 1`), occupied
//! above `occupied_thresh`, free below `free_thresh`, unknown between;
//! in `raw` mode the pixel is the occupancy in per cent (above 100:
//! unknown). The image's first row is the map's highest y.
//!
//! Images are binary (`P5`) or plain (`P2`) PGM, 8 or 16 bits (a 16-bit
//! sample read by its high byte, as an 8-bit image of it would be);
//! map_saver writes PGM. Other formats (PNG, BMP) are refused with the
//! reason; convert them to PGM first. YAML beyond map_server's flat
//! `key: value` lines (nested mappings, anchors, multi-line scalars) is
//! refused too, naming the line and column.
//!
//! [`GridImage::yaml`](crate::GridImage::yaml) and
//! [`GridImage::pgm`](crate::GridImage::pgm) write what this reads.

use std::path::{Path, PathBuf};

use crate::{
    COST_FREE, COST_LETHAL, COST_UNKNOWN, Cell, CellIndex, Grid, GridImage, OccupancyImage,
};

/// What the prior says of a place.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum PriorCell {
    /// Something stands there (a wall on the plan).
    Occupied,
    /// Open floor.
    Free,
    /// The plan says nothing (outside it, or a grey pixel).
    Unknown,
}

/// How map_server turns a pixel into an occupancy.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PriorMode {
    /// Occupied, free or unknown by the thresholds.
    Trinary,
    /// The same, with the occupancy between the thresholds kept.
    Scale,
    /// The pixel is the occupancy in per cent.
    Raw,
}

/// Why a prior map could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PriorError {
    /// A file could not be read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The YAML is not a map_server map description.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Yaml {
        /// The YAML file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The image is not a PGM this reads.
    #[error("{}: byte {offset}: {message}", path.display())]
    Image {
        /// The image file.
        path: PathBuf,
        /// Where in the file, from 0.
        offset: usize,
        /// What is wrong.
        message: String,
    },
}

/// An a priori occupancy map: one occupancy per pixel, `None` where it is
/// unknown.
#[derive(Clone, Debug)]
pub struct PriorMap {
    /// The YAML file it was read from (empty when built in memory).
    pub file: PathBuf,
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The side of a pixel, metres.
    pub resolution_m: f64,
    /// The world pose (x, y, yaw) of the image's lower-left corner.
    pub origin: [f64; 3],
    /// The occupancy of each pixel, 0..=1, row by row from the highest y
    /// down; NaN where unknown.
    occupancy: Vec<f32>,
    /// Above this, occupied.
    pub occupied_thresh: f64,
    /// Below this, free.
    pub free_thresh: f64,
}

impl PriorMap {
    /// Reads a map_server YAML file and the image it names.
    pub fn load(yaml_path: &Path) -> Result<PriorMap, PriorError> {
        let text = std::fs::read_to_string(yaml_path).map_err(|source| PriorError::Io {
            path: yaml_path.to_path_buf(),
            source,
        })?;
        let description = Description::parse(&text, yaml_path)?;
        let image_path = match yaml_path.parent() {
            Some(dir) if Path::new(&description.image).is_relative() => {
                dir.join(&description.image)
            }
            _ => PathBuf::from(&description.image),
        };
        let bytes = std::fs::read(&image_path).map_err(|source| PriorError::Io {
            path: image_path.clone(),
            source,
        })?;
        let pgm = read_pgm(&bytes).map_err(|(offset, message)| PriorError::Image {
            path: image_path,
            offset,
            message,
        })?;
        let occupancy = pgm
            .pixels
            .iter()
            .map(|&p| description.occupancy(p))
            .collect();
        Ok(PriorMap {
            file: yaml_path.to_path_buf(),
            width: pgm.width,
            height: pgm.height,
            resolution_m: description.resolution,
            origin: description.origin,
            occupancy,
            occupied_thresh: description.occupied_thresh,
            free_thresh: description.free_thresh,
        })
    }

    /// The prior of an occupancy image as map_server would read it with
    /// the defaults [`GridImage::yaml`] writes (trinary, not negated).
    pub fn from_image(image: &OccupancyImage) -> PriorMap {
        let description = Description::defaults(image.resolution_m);
        PriorMap {
            file: PathBuf::new(),
            width: image.width,
            height: image.height,
            resolution_m: image.resolution_m,
            origin: [image.origin_m[0], image.origin_m[1], 0.0],
            occupancy: image
                .pixels
                .iter()
                .map(|&p| description.occupancy(p))
                .collect(),
            occupied_thresh: description.occupied_thresh,
            free_thresh: description.free_thresh,
        }
    }

    /// The occupancy (0..=1) at world point (x, y); `None` outside the
    /// image or where the pixel is unknown.
    pub fn occupancy_at(&self, x: f64, y: f64) -> Option<f32> {
        let (col, row) = self.pixel_of(x, y)?;
        let o = self.occupancy[row * self.width + col];
        (!o.is_nan()).then_some(o)
    }

    /// What the prior says at world point (x, y).
    pub fn at(&self, x: f64, y: f64) -> PriorCell {
        match self.occupancy_at(x, y) {
            Some(o) if f64::from(o) > self.occupied_thresh => PriorCell::Occupied,
            Some(o) if f64::from(o) < self.free_thresh => PriorCell::Free,
            _ => PriorCell::Unknown,
        }
    }

    /// What the prior says at the centre of map cell `c` (cells of side
    /// `res`).
    pub fn at_cell(&self, c: CellIndex, res: f64) -> PriorCell {
        let (x, y) = c.centre(res);
        self.at(x, y)
    }

    /// The pixel (column from the left, row from the top) holding world
    /// point (x, y), if the image does.
    fn pixel_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let [ox, oy, yaw] = self.origin;
        let (s, c) = yaw.sin_cos();
        let (dx, dy) = (x - ox, y - oy);
        let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
        let (col, up) = (
            (lx / self.resolution_m).floor(),
            (ly / self.resolution_m).floor(),
        );
        let inside = col >= 0.0 && up >= 0.0 && col < self.width as f64 && up < self.height as f64;
        inside.then(|| (col as usize, self.height - 1 - up as usize))
    }

    /// The world (x, y) centre of the pixel at `col`, `row` (from the top).
    pub fn pixel_centre(&self, col: usize, row: usize) -> (f64, f64) {
        let [ox, oy, yaw] = self.origin;
        let (lx, ly) = (
            (col as f64 + 0.5) * self.resolution_m,
            ((self.height - 1 - row) as f64 + 0.5) * self.resolution_m,
        );
        let (s, c) = yaw.sin_cos();
        (ox + c * lx - s * ly, oy + s * lx + c * ly)
    }

    /// The occupancy of the pixel at `col`, `row` (from the top); NaN
    /// where unknown.
    pub fn pixel(&self, col: usize, row: usize) -> f32 {
        self.occupancy[row * self.width + col]
    }

    /// Whether the pixel at `col`, `row` (from the top) is occupied.
    pub fn pixel_occupied(&self, col: usize, row: usize) -> bool {
        f64::from(self.pixel(col, row)) > self.occupied_thresh
    }
}

impl From<&OccupancyImage> for PriorMap {
    fn from(image: &OccupancyImage) -> PriorMap {
        PriorMap::from_image(image)
    }
}

/// A plan's pixels for [`GridImage`]: [`crate::OCCUPIED`] where
/// `occupied`, [`crate::FREE`] elsewhere on the plan, [`crate::UNKNOWN`]
/// off it.
pub fn plan_pixel(on_plan: bool, occupied: bool) -> u8 {
    match (on_plan, occupied) {
        (false, _) => crate::UNKNOWN,
        (true, true) => crate::OCCUPIED,
        (true, false) => crate::FREE,
    }
}

/// map_server's description of an image.
struct Description {
    image: String,
    resolution: f64,
    origin: [f64; 3],
    negate: bool,
    occupied_thresh: f64,
    free_thresh: f64,
    mode: PriorMode,
}

impl Description {
    fn defaults(resolution: f64) -> Description {
        Description {
            image: String::new(),
            resolution,
            origin: [0.0; 3],
            negate: false,
            occupied_thresh: crate::map_server::OCCUPIED_THRESH,
            free_thresh: crate::map_server::FREE_THRESH,
            mode: PriorMode::Trinary,
        }
    }

    /// The occupancy map_server gives pixel `p`; NaN for unknown.
    fn occupancy(&self, p: u8) -> f32 {
        if self.mode == PriorMode::Raw {
            return if p <= 100 {
                f32::from(p) / 100.0
            } else {
                f32::NAN
            };
        }
        let p = f64::from(p);
        let occ = if self.negate {
            p / 255.0
        } else {
            (255.0 - p) / 255.0
        };
        if occ > self.occupied_thresh {
            1.0
        } else if occ < self.free_thresh {
            0.0
        } else if self.mode == PriorMode::Scale {
            occ as f32
        } else {
            f32::NAN
        }
    }

    fn parse(text: &str, path: &Path) -> Result<Description, PriorError> {
        let err = |line: usize, column: usize, message: String| PriorError::Yaml {
            path: path.to_path_buf(),
            line,
            column,
            message,
        };
        let mut found: Vec<(String, (usize, usize), String)> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = strip_comment(raw);
            if line.trim().is_empty() || line.trim() == "---" {
                continue;
            }
            let indent = line.len() - line.trim_start().len();
            if indent > 0 {
                return Err(err(
                    line_no,
                    1,
                    "map_server's YAML is flat `key: value` lines; nested or continued lines are not read"
                        .into(),
                ));
            }
            let Some(colon) = line.find(':') else {
                return Err(err(line_no, 1, "expected `key: value`".into()));
            };
            let key = line[..colon].trim().to_string();
            let value = line[colon + 1..].trim().to_string();
            let value_column =
                colon + 2 + (line[colon + 1..].len() - line[colon + 1..].trim_start().len());
            if found.iter().any(|(k, _, _)| *k == key) {
                return Err(err(line_no, 1, format!("`{key}` is given twice")));
            }
            found.push((key, (line_no, value_column), value));
        }
        let get = |key: &str| found.iter().find(|(k, _, _)| k == key);
        let required = |key: &str| {
            get(key).ok_or_else(|| err(1, 1, format!("`{key}` is missing (map_server needs it)")))
        };
        let number = |key: &str, (l, c): (usize, usize), v: &str| {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(l, c, format!("`{key}` must be a number, found `{v}`")))
        };
        let (_, at, image) = required("image")?;
        let image = unquote(image).map_err(|m| err(at.0, at.1, m))?;
        if image.is_empty() {
            return Err(err(at.0, at.1, "`image` is empty".into()));
        }
        let (_, at, v) = required("resolution")?;
        let resolution = number("resolution", *at, v)?;
        if resolution <= 0.0 {
            return Err(err(
                at.0,
                at.1,
                format!("`resolution` must be above 0, found {v}"),
            ));
        }
        let (_, at, v) = required("origin")?;
        let origin = parse_origin(v).map_err(|m| err(at.0, at.1, m))?;
        let mut d = Description::defaults(resolution);
        d.image = image;
        d.origin = origin;
        if let Some((_, at, v)) = get("negate") {
            d.negate = match v.as_str() {
                "0" | "false" => false,
                "1" | "true" => true,
                _ => {
                    return Err(err(
                        at.0,
                        at.1,
                        format!("`negate` must be 0 or 1, found `{v}`"),
                    ));
                }
            };
        }
        for (key, slot) in [
            ("occupied_thresh", &mut d.occupied_thresh),
            ("free_thresh", &mut d.free_thresh),
        ] {
            if let Some((_, at, v)) = get(key) {
                let x = number(key, *at, v)?;
                if !(0.0..=1.0).contains(&x) {
                    return Err(err(
                        at.0,
                        at.1,
                        format!("`{key}` must lie in 0..1, found {v}"),
                    ));
                }
                *slot = x;
            }
        }
        if d.free_thresh > d.occupied_thresh {
            let (_, at, _) = get("free_thresh")
                .or(get("occupied_thresh"))
                .expect("one was given");
            return Err(err(
                at.0,
                at.1,
                "`free_thresh` is above `occupied_thresh`".into(),
            ));
        }
        if let Some((_, at, v)) = get("mode") {
            d.mode = match unquote(v).map_err(|m| err(at.0, at.1, m))?.as_str() {
                "trinary" => PriorMode::Trinary,
                "scale" => PriorMode::Scale,
                "raw" => PriorMode::Raw,
                other => {
                    return Err(err(
                        at.0,
                        at.1,
                        format!("`mode` must be trinary, scale or raw, found `{other}`"),
                    ));
                }
            };
        }
        Ok(d)
    }
}

/// The line without a `#` comment (outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '#') if i == 0 || line[..i].ends_with([' ', '\t']) => return &line[..i],
            _ => {}
        }
    }
    line
}

/// A scalar, plain or quoted.
fn unquote(v: &str) -> Result<String, String> {
    for q in ['"', '\''] {
        if let Some(rest) = v.strip_prefix(q) {
            return rest
                .strip_suffix(q)
                .map(str::to_string)
                .ok_or_else(|| format!("the quoted text `{v}` does not end"));
        }
    }
    Ok(v.to_string())
}

/// `[x, y, yaw]`.
fn parse_origin(v: &str) -> Result<[f64; 3], String> {
    let inner = v
        .strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .ok_or_else(|| format!("`origin` must be `[x, y, yaw]`, found `{v}`"))?;
    let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "`origin` must hold three numbers (x, y, yaw), found {}",
            parts.len()
        ));
    }
    let mut origin = [0.0; 3];
    for (slot, p) in origin.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`origin` holds `{p}`, not a number"))?;
    }
    Ok(origin)
}

/// A PGM image's pixels, 8 bits each.
struct Pgm {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
}

/// The largest image read, in pixels (a 400 m square at 5 cm).
const MAX_PIXELS: usize = 8000 * 8000;

/// Reads a PGM (`P5` or `P2`); an error is the byte offset and why.
fn read_pgm(bytes: &[u8]) -> Result<Pgm, (usize, String)> {
    let magic = bytes.get(..2).unwrap_or(bytes);
    let plain = match magic {
        b"P5" => false,
        b"P2" => true,
        _ => {
            let what = if bytes.starts_with(b"\x89PNG") {
                "a PNG image: convert it to PGM (map_saver's format) first"
            } else {
                "not a PGM image (it must start with P5 or P2)"
            };
            return Err((0, what.into()));
        }
    };
    let mut at = 2;
    let mut header = [0usize; 3];
    for slot in &mut header {
        let (value, _, next) = pgm_number(bytes, at)?;
        *slot = value;
        at = next;
    }
    let [width, height, maxval] = header;
    if width == 0 || height == 0 || width.saturating_mul(height) > MAX_PIXELS {
        return Err((
            at,
            format!("an image of {width} × {height} pixels is not read"),
        ));
    }
    if maxval == 0 || maxval > 65535 {
        return Err((at, format!("the largest sample {maxval} is not 1..65535")));
    }
    let n = width * height;
    let scale = |v: usize| -> u8 {
        if maxval == 255 {
            v as u8
        } else {
            ((v * 255 + maxval / 2) / maxval) as u8
        }
    };
    let mut pixels = Vec::with_capacity(n);
    if plain {
        for _ in 0..n {
            let (v, start, next) = pgm_number(bytes, at)?;
            if v > maxval {
                return Err((start, format!("sample {v} is above the largest, {maxval}")));
            }
            pixels.push(scale(v));
            at = next;
        }
        return Ok(Pgm {
            width,
            height,
            pixels,
        });
    }
    // One whitespace byte ends the header.
    at += 1;
    let wide = maxval > 255;
    let need = n * if wide { 2 } else { 1 };
    let data = bytes.get(at..).unwrap_or(&[]);
    if data.len() < need {
        return Err((
            bytes.len(),
            format!(
                "the image ends after {} of its {need} bytes of pixels",
                data.len()
            ),
        ));
    }
    if wide {
        pixels.extend(
            data[..need]
                .chunks_exact(2)
                .map(|b| scale(usize::from(b[0]) << 8 | usize::from(b[1]))),
        );
    } else {
        pixels.extend(data[..need].iter().map(|&v| scale(usize::from(v))));
    }
    Ok(Pgm {
        width,
        height,
        pixels,
    })
}

/// The decimal number after whitespace and `#` comments from `at`, the
/// offset it starts at and the offset after it.
fn pgm_number(bytes: &[u8], mut at: usize) -> Result<(usize, usize, usize), (usize, String)> {
    loop {
        match bytes.get(at) {
            Some(b) if b.is_ascii_whitespace() => at += 1,
            Some(b'#') => {
                while bytes.get(at).is_some_and(|&b| b != b'\n') {
                    at += 1;
                }
            }
            _ => break,
        }
    }
    let start = at;
    let mut value = 0usize;
    while let Some(&b) = bytes.get(at).filter(|b| b.is_ascii_digit()) {
        value = value
            .checked_mul(10)
            .and_then(|v| v.checked_add(usize::from(b - b'0')))
            .ok_or((start, "a number too large".to_string()))?;
        at += 1;
    }
    if at == start {
        let what = match bytes.get(at) {
            None => "the image ends where a number was expected".to_string(),
            Some(b) => format!("expected a number, found byte 0x{b:02x}"),
        };
        return Err((start, what));
    }
    Ok((value, start, at))
}

impl<T> GridImage<T> {
    /// The world (x, y) centre of the pixel at `col`, `row` (from the top).
    pub fn pixel_centre(&self, col: usize, row: usize) -> (f64, f64) {
        (
            self.origin_m[0] + (col as f64 + 0.5) * self.resolution_m,
            self.origin_m[1] + ((self.height - 1 - row) as f64 + 0.5) * self.resolution_m,
        )
    }
}

/// The prior fused into the world model with its own weight.
///
/// A cell's sensor evidence says occupied (lethal: 1), free (0) or, for
/// something below the step height, its cost's share of lethal; it is
/// worth `confidence / hit_rise` returns (the returns that raised it to
/// where it is). The prior says its occupancy and is worth `weight`
/// returns. The fused occupancy is their weighted mean,
///
/// ```text
/// fused = (weight · prior + n · sensor) / (weight + n),   n = confidence / hit_rise,
/// ```
///
/// either side dropping out where it knows nothing. Where the scanner
/// has not looked the plan stands. With a weight of 1 (the scenarios'
/// default) the plan counts as one return: the two returns that make a
/// cell lethal on the scanner's own evidence (0.6 ≥ the 0.5 threshold,
/// with the default `hit_rise` 0.3) make it lethal against a plan that
/// says free (2 / 3 = 0.67 occupied); a plan's wall the scanner sees as
/// floor at full confidence (the cap, 1 / 0.3 = 3.3 returns) falls to
/// 1 / 4.3 = 0.23: a costly cell, no longer lethal. A weight of 4 makes
/// the plan outweigh the scanner's fullest look (a new partition stays
/// at 0.45, costly, not lethal). The fused cost ([`Fusion::cost`]) is
/// lethal above map_server's `occupied_thresh` (0.65), the cell's own
/// cost below `free_thresh` (0.196; free where only the prior speaks),
/// and between the two a cost rising from 1 to 253 with the occupancy: a
/// planner goes round it if it can.
#[derive(Clone, Debug)]
pub struct Fusion {
    prior: PriorMap,
    weight: f32,
    hit_rise: f32,
}

impl Fusion {
    /// `prior` worth `weight` returns, against evidence that rises by
    /// `hit_rise` a return ([`crate::SensorModel::hit_rise`]).
    pub fn new(prior: PriorMap, weight: f64, hit_rise: f64) -> Fusion {
        Fusion {
            prior,
            weight: weight.max(0.0) as f32,
            hit_rise: hit_rise.max(1e-6) as f32,
        }
    }

    /// The prior.
    pub fn prior(&self) -> &PriorMap {
        &self.prior
    }

    /// The prior's occupancy at the centre of map cell `c` (cells of side
    /// `res`); `None` where it says nothing.
    pub fn prior_at(&self, c: CellIndex, res: f64) -> Option<f32> {
        let (x, y) = c.centre(res);
        self.prior.occupancy_at(x, y)
    }

    /// The fused occupancy of a cell whose evidence is `cell` (`None`:
    /// outside the map) where the prior says `prior`; `None` when neither
    /// knows anything.
    pub fn occupancy(&self, cell: Option<&Cell>, prior: Option<f32>) -> Option<f32> {
        let (sensor, n) = match cell {
            Some(cell) if cell.is_known() => {
                (sensor_occupancy(cell), cell.confidence / self.hit_rise)
            }
            _ => (0.0, 0.0),
        };
        let (p, w) = match prior {
            Some(p) if self.weight > 0.0 => (p, self.weight),
            _ => (0.0, 0.0),
        };
        (n + w > 0.0).then(|| (w * p + n * sensor) / (w + n))
    }

    /// The fused cost of a cell (see the type's documentation).
    pub fn cost(&self, cell: Option<&Cell>, prior: Option<f32>) -> u8 {
        let Some(o) = self.occupancy(cell, prior) else {
            return COST_UNKNOWN;
        };
        let (occupied, free) = (
            self.prior.occupied_thresh as f32,
            self.prior.free_thresh as f32,
        );
        if o > occupied {
            COST_LETHAL
        } else if o < free {
            cell.filter(|c| c.is_known())
                .map_or(COST_FREE, |c| c.cost.min(COST_LETHAL - 1))
        } else {
            let share = ((o - free) / (occupied - free).max(1e-6)).clamp(0.0, 1.0);
            1 + (share * 252.0).round() as u8
        }
    }

    /// The fused cost of map cell `c` of `grid`.
    pub fn cost_of(&self, grid: &Grid, c: CellIndex) -> u8 {
        self.cost(grid.get(c), self.prior_at(c, grid.resolution_m()))
    }
}

/// A map a robot plans on: what each cell costs it to enter.
pub trait Traversability {
    /// The side of a cell, metres.
    fn cell_side_m(&self) -> f64;
    /// The cost of cell `c` ([`COST_FREE`] .. [`COST_LETHAL`], or
    /// [`COST_UNKNOWN`], also outside the map).
    fn cost_at(&self, c: CellIndex) -> u8;
    /// Whether the robot must not enter cell `c`.
    fn lethal_at(&self, c: CellIndex) -> bool {
        self.cost_at(c) == COST_LETHAL
    }
}

impl Traversability for Grid {
    fn cell_side_m(&self) -> f64 {
        self.resolution_m()
    }
    fn cost_at(&self, c: CellIndex) -> u8 {
        self.get(c).map_or(COST_UNKNOWN, |cell| cell.cost)
    }
    fn lethal_at(&self, c: CellIndex) -> bool {
        self.get(c).is_some_and(Cell::is_lethal)
    }
}

/// A grid fused with a prior: its [`Fusion::cost_of`] each cell.
#[derive(Copy, Clone)]
pub struct Fused<'a> {
    /// The scanner's map.
    pub grid: &'a Grid,
    /// The prior and its weight.
    pub fusion: &'a Fusion,
}

impl Traversability for Fused<'_> {
    fn cell_side_m(&self) -> f64 {
        self.grid.resolution_m()
    }
    fn cost_at(&self, c: CellIndex) -> u8 {
        self.fusion.cost_of(self.grid, c)
    }
}

/// What a known cell's evidence says of its occupancy: 1 lethal, 0 free,
/// a low obstacle's cost as its share of lethal.
fn sensor_occupancy(cell: &Cell) -> f32 {
    match cell.cost {
        COST_LETHAL => 1.0,
        COST_UNKNOWN => 0.0,
        c => f32::from(c) / f32::from(COST_LETHAL),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(width: usize, height: usize, pixels: Vec<u8>) -> OccupancyImage {
        GridImage {
            width,
            height,
            pixels,
            resolution_m: 0.5,
            origin_m: [-1.0, 2.0],
        }
    }

    fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("cowcatcher-prior-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_written_map_reads_back_pixel_for_pixel_in_the_world() {
        // 3 × 2 pixels of 0.5 m, lower-left corner at (−1, 2): the top row
        // spans y 2.5..3.0, the bottom row y 2.0..2.5.
        use crate::{FREE, OCCUPIED, UNKNOWN};
        let img = image(3, 2, vec![OCCUPIED, FREE, UNKNOWN, FREE, FREE, OCCUPIED]);
        let dir = temp_dir("roundtrip");
        write(&dir, "plan.pgm", &img.pgm());
        let yaml = write(&dir, "plan.yaml", img.yaml("plan.pgm").as_bytes());
        let prior = PriorMap::load(&yaml).unwrap();
        assert_eq!((prior.width, prior.height), (3, 2));
        assert_eq!(prior.at(-0.9, 2.9), PriorCell::Occupied);
        assert_eq!(prior.at(-0.4, 2.9), PriorCell::Free);
        assert_eq!(prior.at(0.1, 2.9), PriorCell::Unknown);
        assert_eq!(prior.at(0.4, 2.1), PriorCell::Occupied);
        assert_eq!(prior.at(-0.9, 2.1), PriorCell::Free);
        // Off the image.
        assert_eq!(prior.at(-1.1, 2.1), PriorCell::Unknown);
        assert_eq!(prior.at(0.6, 2.1), PriorCell::Unknown);
        assert_eq!(prior.at(0.0, 3.1), PriorCell::Unknown);
        // NaN (unknown) is not equal to itself: compare as printed.
        let in_memory = PriorMap {
            file: yaml.clone(),
            ..PriorMap::from_image(&img)
        };
        assert_eq!(format!("{prior:?}"), format!("{in_memory:?}"));
        assert_eq!(prior.pixel_centre(2, 1), (0.25, 2.25));
        assert_eq!(img.pixel_centre(2, 1), (0.25, 2.25));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn thresholds_negate_yaw_and_plain_pgm_follow_map_server() {
        let dir = temp_dir("rules");
        // Plain PGM, maxval 100: samples 0 (black), 50 (mid grey), 100 (white).
        write(&dir, "p.pgm", b"P2\n# a comment\n3 1\n100\n0 50 100\n");
        let yaml = write(
            &dir,
            "p.yaml",
            b"image: \"p.pgm\"  # quoted\nresolution: 1\norigin: [0, 0, 1.5707963267948966]\nnegate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        );
        let prior = PriorMap::load(&yaml).unwrap();
        // Negated: black is free, white occupied; grey 128/255 = 0.50 unknown.
        // The image is turned 90° about the origin: its x runs along world y.
        assert_eq!(prior.at(-0.5, 0.5), PriorCell::Free);
        assert_eq!(prior.at(-0.5, 1.5), PriorCell::Unknown);
        assert_eq!(prior.at(-0.5, 2.5), PriorCell::Occupied);
        assert_eq!(prior.at(0.5, 0.5), PriorCell::Unknown);
        let raw = write(
            &dir,
            "r.yaml",
            b"image: p.pgm\nmode: raw\nresolution: 1\norigin: [0, 0, 0]\n",
        );
        let prior = PriorMap::load(&raw).unwrap();
        // Raw: the scaled samples 0, 128, 255 are 0 %, above 100 (unknown) and unknown.
        assert_eq!(prior.occupancy_at(0.5, 0.5), Some(0.0));
        assert_eq!(prior.occupancy_at(1.5, 0.5), None);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn bad_descriptions_name_the_line_and_column() {
        let dir = temp_dir("bad");
        let cases: [(&str, &str); 7] = [
            (
                "image: a.pgm\nresolution: fast\norigin: [0, 0, 0]\n",
                "bad.yaml:2:13: `resolution` must be a number, found `fast`",
            ),
            (
                "image: a.pgm\nresolution: 0.05\n",
                "bad.yaml:1:1: `origin` is missing",
            ),
            (
                "image: a.pgm\nresolution: 0.05\norigin: [0, 0]\n",
                "bad.yaml:3:9: `origin` must hold three numbers",
            ),
            (
                "image: a.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 2\n",
                "bad.yaml:4:9: `negate` must be 0 or 1",
            ),
            (
                "image: a.pgm\nimage: b.pgm\n",
                "bad.yaml:2:1: `image` is given twice",
            ),
            (
                "image: a.pgm\n  nested: 1\n",
                "bad.yaml:2:1: map_server's YAML is flat",
            ),
            (
                "image: a.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: fancy\n",
                "bad.yaml:4:7: `mode` must be trinary, scale or raw",
            ),
        ];
        for (text, expected) in cases {
            let yaml = write(&dir, "bad.yaml", text.as_bytes());
            let message = PriorMap::load(&yaml).unwrap_err().to_string();
            let tail = message.rsplit('/').next().unwrap();
            assert!(tail.starts_with(expected), "{text:?}: {message}");
        }
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn bad_images_name_the_byte() {
        let cases: [(&[u8], usize, &str); 5] = [
            (b"\x89PNG\r\n", 0, "a PNG image"),
            (
                b"P5\n2 2\n255\n\x00\x01\x02",
                14,
                "the image ends after 3 of its 4 bytes",
            ),
            (b"P5\n2 x\n255\n", 5, "expected a number, found byte 0x78"),
            (
                b"P2\n2 1\n9\n3 10\n",
                11,
                "sample 10 is above the largest, 9",
            ),
            (b"P5\n0 2\n255\n", 10, "an image of 0 × 2 pixels"),
        ];
        for (bytes, offset, expected) in cases {
            let Err((at, message)) = read_pgm(bytes) else {
                panic!("{bytes:?} was read");
            };
            assert_eq!(at, offset, "{message}");
            assert!(message.starts_with(expected), "{message}");
        }
        let sixteen = read_pgm(b"P5\n2 1\n65535\n\xff\xff\x80\x00").ok().unwrap();
        assert_eq!(sixteen.pixels, vec![255, 128]);
    }

    /// A known cell of `class` and `cost` at `confidence`.
    fn cell(class: crate::Class, cost: u8, confidence: f32) -> Cell {
        let mut c = Cell::default();
        (c.class, c.cost, c.confidence) = (class, cost, confidence);
        c
    }

    fn fusion(weight: f64) -> Fusion {
        let img = image(1, 1, vec![crate::OCCUPIED]);
        Fusion::new(PriorMap::from_image(&img), weight, 0.3)
    }

    #[test]
    fn the_fused_occupancy_is_the_weighted_mean_of_plan_and_returns() {
        use crate::Class;
        let f = fusion(1.0);
        let wall = cell(Class::Obstacle, COST_LETHAL, 0.6);
        let floor = cell(Class::Floor, COST_FREE, 1.0);
        // Neither knows: unknown.
        assert_eq!(f.occupancy(None, None), None);
        assert_eq!(f.cost(Some(&Cell::default()), None), COST_UNKNOWN);
        // The plan alone: its word, lethal or free.
        assert_eq!(f.occupancy(None, Some(1.0)), Some(1.0));
        assert_eq!(f.cost(None, Some(1.0)), COST_LETHAL);
        assert_eq!(f.cost(None, Some(0.0)), COST_FREE);
        // Two returns (0.6 / 0.3) of a new partition against a plan that
        // says free: 2 / 3 occupied, above 0.65: lethal.
        let o = f.occupancy(Some(&wall), Some(0.0)).unwrap();
        assert!((o - 2.0 / 3.0).abs() < 1e-6, "{o}");
        assert_eq!(f.cost(Some(&wall), Some(0.0)), COST_LETHAL);
        // A plan's wall seen as floor at full confidence (3.33 returns):
        // 1 / 4.33 = 0.231, between the thresholds: costly, 1 + 252 ·
        // (0.231 − 0.196) / (0.65 − 0.196), rounded: 1 + 19 = 20.
        let o = f.occupancy(Some(&floor), Some(1.0)).unwrap();
        assert!((o - 1.0 / (1.0 + 1.0 / 0.3)).abs() < 1e-6, "{o}");
        assert_eq!(f.cost(Some(&floor), Some(1.0)), 20);
        // Weighted 4, the plan's wall outweighs it: 4 / 7.33 = 0.545, cost 195.
        assert_eq!(fusion(4.0).cost(Some(&floor), Some(1.0)), 195);
        // Weight 0: the scanner alone.
        assert_eq!(fusion(0.0).cost(Some(&floor), Some(1.0)), COST_FREE);
        assert_eq!(fusion(0.0).occupancy(None, Some(1.0)), None);
    }

    #[test]
    fn below_the_free_threshold_a_cell_keeps_its_own_cost() {
        use crate::Class;
        let f = fusion(1.0);
        // A 2 cm lip the robot steps over: cost 100 of 254, seen fully
        // (3.33 returns) where the plan says free: 3.33 · 100/254 / 4.33
        // = 0.303 occupied: costly by the fusion's scale (1 + round(252 ·
        // 0.107 / 0.454) = 1 + round(59.3) = 60).
        let lip = cell(Class::Obstacle, 100, 1.0);
        assert_eq!(f.cost(Some(&lip), Some(0.0)), 60);
        // A faint lip (cost 20): 0.06, below 0.196: its own cost stands.
        let faint = cell(Class::Obstacle, 20, 1.0);
        assert_eq!(f.cost(Some(&faint), Some(0.0)), 20);
        // And the prior's lookup: the single occupied pixel of 0.5 m at (−1, 2).
        assert_eq!(f.prior_at(CellIndex::new(-2, 4), 0.5), Some(1.0));
        assert_eq!(f.prior_at(CellIndex::new(0, 4), 0.5), None);
    }
}
