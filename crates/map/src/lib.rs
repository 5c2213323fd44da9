//! The cowcatcher's world model: scans from a tilted LMS 200 fused into a
//! scrolling, vehicle-centred 2.5D grid that knows floor, obstacles,
//! overhangs and drop-offs, and what each means for a robot of a given
//! height and step height.
//!
//! The mapper reads only [`scan::Scan`]: it does not know whether a scan came
//! from the simulator, the serial driver or a recording.
//!
//! ```
//! use map::{Class, MapConfig, Mapper, synth::{Scene, SceneBox}};
//! use scan::{Motion, Mount, Pose2, Units, Variant};
//!
//! // A 12° mount at 1.1 m; a box 0.6 m high, 3.02 m ahead.
//! let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
//! let scene = Scene {
//!     boxes: vec![SceneBox::solid([3.02, -0.5, 0.0], [3.3, 0.5, 0.6])],
//!     ..Scene::default()
//! };
//! let mut mapper = Mapper::new(MapConfig::default(), mount).unwrap();
//! for i in 0..3 {
//!     let motion = Motion::stationary(Pose2::default(), i as f64 * 0.03);
//!     let scan = scene.scan(Variant::FOV180_RES05, Units::Mm, &mount, motion, i, i as f64 * 0.03);
//!     mapper.integrate(&scan);
//! }
//! let grid = mapper.grid();
//! // The centre beam meets the box's face 3.02 m ahead, 1.1 − 3.02 tan 12° = 0.46 m up:
//! // the box is lethal there.
//! let face = grid.get(grid.cell_of(3.03, 0.0)).unwrap();
//! assert_eq!(face.class, Class::Obstacle);
//! assert!(face.is_lethal());
//! // The tilted plane meets the floor 1.1 / tan 12° = 5.175 m ahead.
//! let floor = grid.get(grid.cell_of(5.17, 1.0)).unwrap();
//! assert_eq!(floor.class, Class::Floor);
//! assert!(!floor.is_lethal());
//! ```
//!
//! # Frames and transforms
//!
//! REP 103 throughout: x forward, y left, z up, the world floor at z = 0.
//! Each beam has its own time and so its own vehicle pose
//! (`scan.motion.pose_at(beam.t_s)`); [`sensor_pose_in_world`] composes the
//! vehicle pose with [`scan::Mount::sensor_to_vehicle`] (the seed paper's
//! homogeneous matrix, rotation −θ about the lateral axis and H up, with
//! its y-forward axes renamed), and [`beam_endpoint_world`] puts a range in
//! the world. [`SensorRig`] is the same computation prepared for many beams;
//! it gives each beam's [`scan::BeamRay`], which says where the beam meets
//! the floor. The mapper works out the directions of every variant's beams
//! once, at start-up, and keeps the heading's sine and cosine while it does
//! not change.
//!
//! # The grid
//!
//! [`Grid`] holds `n × n` cells (`n = round(size_m / resolution_m)`,
//! 320 by default), allocated at start-up, each with a 4-byte mark beside
//! it for the fusion: whether the cell holds spans, and which beam of the
//! scan being fused last reached it. World cell
//! `(floor(x / res), floor(y / res))` lives in slot `(x mod n, y mod n)`.
//! Before each scan the window is centred on the vehicle's cell (at the
//! scan's end); when that cell changed, the window moves by whole cells and
//! only the slots of the columns and rows that enter are reset. Nothing is
//! copied and memory does not depend on the distance travelled. A jump of a
//! whole window or more resets every slot exactly once.
//!
//! A beam passes over the cells its plan trace crosses, found by a 2D DDA
//! (Amanatides–Woo) clipped to the window. The walk reads and writes only
//! the marks (and the cells that hold spans, which a pass can contradict);
//! each reached cell's `last_seen_s` is written from its mark once, at the
//! end of the scan. [`for_each_cell_on_segment`] is
//! the same walk over a whole segment, for anyone who marks cells along
//! lines (the scenario judge marks what beams swept with it).
//!
//! # The evidence model
//!
//! Each cell keeps its evidence and derives its public layers from it after
//! every change:
//!
//! - **Floor**: returns within [`SensorModel::floor_tolerance_m`] above the
//!   floor (or the robot's step height, when that is less: a 3.5 cm base
//!   is in the way of a robot that steps 3 cm) (or down to
//!   [`SensorModel::drop_tolerance_m`] below it) raise the
//!   floor confidence; their heights feed the floor's elevation.
//! - **Spans**: a return above the floor tolerance falls into a height
//!   interval `[lo, hi]` of the cell: it extends the span it lies within
//!   [`SensorModel::merge_gap_m`] of, or starts a new one (at most
//!   [`MAX_SPANS`]; a return far from both when two exist joins the nearer).
//!   Each span has its own confidence and weighted-mean height. Spans that
//!   grow into each other merge.
//! - **Negative evidence**: a beam that passes over a cell between heights
//!   `za` and `zb` says the cell holds nothing there. It lowers, by
//!   [`SensorModel::pass_fall`], the confidence of every span it runs
//!   through: a span `[lo, hi]` is contradicted by a pass reaching
//!   `[lo − tol, hi − tol]` (tol = [`SensorModel::surface_tolerance_m`]:
//!   a beam grazing just above a surface it is about to hit says nothing
//!   against it; the tolerance holds only in the last
//!   [`GRAZE_DISTANCE_M`] before the beam's end, so a horizontal beam
//!   running at its own height through where something stood does clear
//!   it). The lowest span, when it *stands on the floor* (no floor
//!   seen in the cell, or its underside within
//!   [`MapConfig::min_overhang_clearance_m`] of it), is contradicted by any
//!   pass below its top: a thing standing on the floor and reaching above h
//!   must fill h. This clears a person who walked away in a few scans. A
//!   table top is a span high above floor that was seen in the same cell
//!   (an overhang): grazing passes above it do not touch it, and a pass
//!   beneath it costs it only [`SensorModel::pass_under_fall`]. A tilted
//!   scanner looks under a real table top only before it sees the top (once
//!   seen, the top hides what lies beyond it), so repeated passes under a
//!   recorded overhang mean it has gone: a person who stepped onto floor
//!   seen before and walked on leaves an "overhang" that wears away in a
//!   dozen scans. A span whose confidence reaches 0 is removed.
//!   A pass counts only where the beam's trace runs at least
//!   [`SensorModel::min_pass_fraction`] of a cell through it: corner clips,
//!   and the part of a cell behind a pane the beam went through, say little.
//! - **Missing floor**: a return more than the drop tolerance below the
//!   floor means the floor was missing where the beam crossed z = 0: that
//!   cell (not the one the beam ended in, which may lie under the floor's
//!   edge) gains drop-off confidence and loses floor confidence; a floor
//!   return does the opposite. A no-echo beam whose floor point lies
//!   [`SensorModel::no_echo_margin_m`] within the range limit counts the
//!   same, where a floor of [`SensorModel::floor_echo_remission`] would
//!   have echoed at that range and angle (a grazed floor fades before the
//!   range limit: no echo from beyond is no evidence). No-echo beams also pass (clear) along their length up to their
//!   floor point or the range limit.
//!
//! Every confidence rises by [`SensorModel::hit_rise`] per return and falls
//! by [`SensorModel::pass_fall`] per contradiction, linearly, clamped to
//! `0..=`[`SensorModel::max_confidence`] (Oskard's confidence-based
//! mapping); evidence counts once it reaches
//! [`SensorModel::occupied_threshold`]. A surface that returns a fraction
//! `p` of the beams reaching it and lets the others through accumulates when
//! `p > fall / (rise + fall)`, 0.21 with the defaults: a pane of glass that
//! returns one beam in three builds up, even where beams cross it obliquely. Elevations are weighted averages
//! `(w · mean + z) / (w + 1)`, `w` counting returns up to
//! [`SensorModel::elevation_weight_max`].
//!
//! Derived layers ([`Cell`]): the class is [`Class::Obstacle`] when the
//! lowest confident span stands on the floor, [`Class::DropOff`] when the
//! drop-off confidence counts (and no obstacle stands there),
//! [`Class::Overhang`] for a confident span with floor seen beneath it,
//! [`Class::Floor`] for confident floor and nothing else, and
//! [`Class::Unknown`] otherwise. The clearance is the lowest confident
//! span's underside above the floor (0 when it stands on the floor,
//! infinite when there is none). The cost, for the configured [`Robot`], is
//! lethal when a confident span reaches above the step height with its
//! underside below the robot's height, or on a drop-off; free on floor and
//! under overhangs the robot fits beneath; 1–253 for things below the step
//! height; unknown where nothing is known. The provenance records the last
//! evidence (scan, beam, time, sensed height, kind) that raised what the
//! class rests on.
//!
//! Three layers, then: the *elevation* layer (each cell's heights), the
//! *obstacle* layer (its class and the cost for the robot, lethal where it
//! must not go), and the *hallway* layer ([`hallway::Hallway`]): the free
//! corridor ahead of the vehicle, read off the cost layer station by
//! station as a centre line and a width, going round what stands in the
//! way where there is room and ending where nothing lets it through or no
//! beam has seen. The hallway layer is computed on demand
//! from a pose; recordings carry it with every map frame (`/hallway`, the
//! `record` crate).
//!
//! An a priori map ([`PriorMap`], a building plan as map_server stores
//! it) is what the scans can be registered against: the
//! [`localise::Localiser`] matches the wall points of each quarter second
//! of scans on the plan's walls and keeps the correction (world ←
//! odometry) that takes the odometry's drift out; a scan corrected by it
//! before the mapper integrates it maps in the plan's frame.
//!
//! Beside them, the *type* layer ([`types::TypeLayer`]) says what kind of
//! object each cell holds (wall, table, wall-mounted overhang, pole, low
//! obstacle, something moving, drop-off, glass, floor), with a confidence
//! per type raised or lowered linearly by each classification of the
//! cell from the 2.5D geometry of it and its neighbours, as the seed
//! paper's world model does. Its owner updates it with the cells beams
//! reached since its last update; it reads the grid and never changes it.
//! [`type_cost::type_cost`] makes confidence a cost factor: a cell's cost
//! from its height and its types' confidences.
//!
//! # Raised floors: ramps and the levels they lead to
//!
//! The floor is at z = 0, but a ramp rises from it and a level it leads
//! to lies above it. At the end of each scan the cells it reached are
//! *settled*: a cell whose lowest confident span is thin (at most 3 cm:
//! a surface, not a vertical face) and lies within a ramp's rise of a
//! neighbour's floor (`res · tan(max_slope_deg)` + 5 mm of noise, among
//! its four neighbours; a floor at z = 0 or a raised one) is *raised
//! floor* at that height ([`Cell::raised_floor_m`]): [`Class::Floor`],
//! free, and what stands on it is judged from its height. It is lethal
//! as an *edge* when another neighbour's floor lies more than the step
//! height above or below it (a ramp's side drop, a step, a level's
//! edge; or the floor two cells away past a cell that shows none, as in
//! the shadow a ramp's side casts), or when the cells in line either
//! side make it steeper than [`Robot::max_slope_deg`]. Each change
//! settles the cells beside it and two away in turn (every cell the
//! scan reached first, then what their changes reach, within a budget),
//! so a ramp seen from its foot joins the floor cell by cell and a
//! level with it. A box's top, however flat, joins nothing: its sides
//! stand between it and the floor. A floor sensed in a cell above
//! z = 0 (a ramp's foot, below the span tolerance) carries a raised floor
//! on only once it has joined one itself, and a span over floor sensed
//! well below it in the same cell (a wall's foot) is no surface, so the
//! foot of a wall does not lead up it. Where a ramp's surface lies just
//! above the floor tolerance, its returns split between floor and span;
//! its height is the mean of both (the span alone holds the returns that
//! read high).
//!
//! The steepness is read over the widest run of the five cells in line
//! through the cell (two either side) that goes on from it without a
//! step. A slope steeper than the robot climbs by more than two
//! surfaces' noise (1 cm over the run: 2.9° over 0.2 m) is lethal; one
//! steeper than the robot climbs but within that noise is *costly*
//! (cost 253, not lethal: a planner goes round it if it can), so a 1:12
//! ramp, whose cells read up to 2° steeper than it is (range noise, an
//! IMU's wander between the scans that saw them), is floor to a 6°
//! robot, and a slope between the robot's limit and about 3° more is
//! costly, not an obstacle.
//!
//! A vehicle standing level ([`LEVEL_DEG`], by its scans' attitude) on
//! a raised floor (its [`Mapper::height_m`] above the floor tolerance)
//! knows the floor under it: a thin surface within the floor tolerance
//! of its height is raised floor there as the floor at z = 0 is, joined
//! or not. Driving onto a ramp, the pitch makes the scan line leap
//! ahead and back, so cells of the level are seen once or never; the
//! level beyond them is floor all the same once the vehicle stands on
//! it.
//!
//! # Limitations
//!
//! - Odometry gives no height. With scans that carry the body's attitude
//!   (an IMU's) the mapper climbs as they say ([`Mapper::height_m`]: the
//!   distance driven times the sine of the pitch) and places each scan
//!   that high; without, it takes the vehicle to stay at z = 0, so a
//!   robot that drives up a ramp maps what it sees from there too low. A
//!   raised floor is joined only through cells seen (a cell between that
//!   no beam made sure of may be bridged): a ramp whose foot no beam
//!   reached stays an obstacle until the vehicle stands level at its
//!   height. On the ramp-climbing test (a 1:12 ramp up to a landing
//!   0.5 m up) the false positives are 0.7 % of the cells seen with an
//!   IMU whose error wanders (0.01° or 0.1°), 24 % with a 0.1° error
//!   drawn afresh each scan (cell to cell the ramp then reads steeper
//!   than it is), 40 % with no IMU. Seen while the body pitches onto a
//!   ramp, a level's cells not yet joined are obstacles (a thin surface
//!   above the floor, joined to nothing, may be a table's top) until
//!   they join or the vehicle stands on the level. A surface at the height of the level
//!   the vehicle stands on is floor wherever it is: a bench seat 0.45 m
//!   up seen from a mezzanine 0.45 m up, beyond its edge, reads as floor
//!   (the edge between is lethal all the same).
//! - 2.5D with at most two spans per cell: a third distinct object in one
//!   cell's column merges with the nearer span, and a span never shrinks
//!   (only its confidence falls): a person who stood under a table top,
//!   merged with it, and left takes the table top's span with them until
//!   the top is seen again.
//! - Whether something high is an overhang rests on floor seen in the same
//!   cell, at any time before: something that appears above floor seen
//!   earlier (a person stepping into view at a distance, first seen at
//!   their knees) is taken for an overhang until it is seen lower. Space
//!   under an overhang is assumed free; an obstacle there that no beam
//!   reached is not known.
//! - Cells hold confidences, not probabilities, and neighbours are
//!   independent: there is no inflation by the robot's footprint (the
//!   planner's job) and no smoothing.
//! - The floor is the plane z = 0 of the odometry frame: a sloping floor,
//!   or a vehicle that pitches and rolls, reads as obstacles and drop-offs.
//!   Drops shallower than the drop tolerance (6 cm by default) are floor.
//! - `elevation_mean_m` averages every return the cell's evidence rests on
//!   (floor and spans): on a wall's face it is the mean height the beams met
//!   it at, not the wall's top; `elevation_max_m` is the top of what was
//!   seen. A scanner tilted down never sees above its own height.
//! - Confidence is a bounded random walk: a surface that returns a fraction
//!   of beams near the break-even fraction (glass at one in three is close)
//!   keeps most of its cells, not all of them, and which ones varies.
//! - A no-echo beam is taken for free space along its length: a surface
//!   too dark to return within the range limit is cleared.
//! - Mixed pixels (a spot split across an edge) land between two surfaces
//!   and make weak spans there; they count once repeated.
//! - Beams are fused one by one at their own time, but the window scrolls
//!   once per scan, to the vehicle's cell at the scan's end.
//! - Poses further than [`MAX_POSITION_M`] from the origin are refused.

mod archive;
mod cell;
mod config;
mod grid;
pub mod hallway;
pub mod localise;
mod map_server;
mod mapper;
mod prior;
pub mod synth;
mod transform;
mod traverse;
pub mod type_cost;
pub mod types;

pub use cell::{
    COST_FREE, COST_LETHAL, COST_UNKNOWN, Cell, Class, EvidenceKind, MAX_SPANS, Provenance, Span,
};
pub use config::{
    MAX_CELLS_PER_SIDE, MIN_CELLS_PER_SIDE, MapConfig, MapConfigError, Robot, SensorModel,
};
pub use grid::{CellIndex, CellRect, Census, Extent, Grid};
pub use map_server::{
    ElevationImage, FREE, GridImage, NO_ELEVATION, OCCUPIED, OccupancyImage, UNKNOWN,
};
pub use mapper::{
    GRAZE_DISTANCE_M, IntegrateStats, LEVEL_DEG, MAX_POSITION_M, Mapper, STEADY_ACCEL_MPS2,
};
pub use prior::{
    Fused, Fusion, PriorCell, PriorError, PriorMap, PriorMode, Traversability, plan_pixel,
};
pub use transform::{SensorRig, beam_endpoint_world, sensor_pose_in_world};
pub use traverse::{MAX_SEGMENT_CELLS, for_each_cell_on_segment, for_each_index_on_segment};

#[cfg(test)]
mod scroll_tests;
