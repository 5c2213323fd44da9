//! Transforms over time: samples of one moving frame, and the tree of
//! frames /tf and /tf_static describe.

use std::collections::{BTreeSet, HashMap};

use scan::Mount;

use crate::geometry::Transform;

/// How many frames a chain may hold before it is taken for a loop.
const MAX_CHAIN: usize = 64;

/// A transform at a time.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Sample {
    /// Seconds.
    pub t_s: f64,
    /// The transform then.
    pub transform: Transform,
}

/// The samples of one moving transform, in time order once [`Samples::sort`]ed.
#[derive(Clone, Debug, Default)]
pub struct Samples(Vec<Sample>);

impl Samples {
    /// Adds a sample.
    pub fn push(&mut self, t_s: f64, transform: Transform) {
        self.0.push(Sample { t_s, transform });
    }

    /// Puts the samples in time order (stable: equal stamps keep their order).
    pub fn sort(&mut self) {
        self.0.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    }

    /// The transform at `t_s`, interpolated between the samples either side,
    /// and whether `t_s` lay outside the samples' span (the nearest is then
    /// taken). `None` when there are no samples.
    pub fn at(&self, t_s: f64) -> Option<(Transform, bool)> {
        let first = self.0.first()?;
        let last = self.0.last()?;
        if t_s < first.t_s {
            return Some((first.transform, true));
        }
        if t_s > last.t_s {
            return Some((last.transform, true));
        }
        let after = self.0.partition_point(|s| s.t_s < t_s);
        let b = &self.0[after.min(self.0.len() - 1)];
        if after == 0 || b.t_s == t_s {
            return Some((b.transform, false));
        }
        let a = &self.0[after - 1];
        let f = (t_s - a.t_s) / (b.t_s - a.t_s);
        Some((a.transform.lerp(&b.transform, f), false))
    }
}

/// How a frame hangs from its parent.
#[derive(Clone, Debug)]
enum Link {
    /// Fixed (/tf_static).
    Static(Transform),
    /// Moving (/tf).
    Dynamic(Samples),
}

#[derive(Clone, Debug)]
struct Edge {
    parent: String,
    link: Link,
}

/// Why a transform could not be looked up.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NoChain {
    /// The frames the tree knows, sorted.
    pub frames_seen: Vec<String>,
}

/// The tree of frames: each child frame with its parent and its transform.
#[derive(Clone, Debug, Default)]
pub struct TfTree {
    edges: HashMap<String, Edge>,
}

impl TfTree {
    /// Adds a sample of a moving transform from /tf.
    pub fn add_dynamic(&mut self, parent: &str, child: &str, t_s: f64, transform: Transform) {
        let edge = self.edges.entry(child.to_string()).or_insert_with(|| Edge {
            parent: parent.to_string(),
            link: Link::Dynamic(Samples::default()),
        });
        if edge.parent != parent || !matches!(edge.link, Link::Dynamic(_)) {
            // A frame has one parent: the latest word on it wins.
            *edge = Edge {
                parent: parent.to_string(),
                link: Link::Dynamic(Samples::default()),
            };
        }
        if let Link::Dynamic(samples) = &mut edge.link {
            samples.push(t_s, transform);
        }
    }

    /// Adds a fixed transform from /tf_static.
    pub fn add_static(&mut self, parent: &str, child: &str, transform: Transform) {
        self.edges.insert(
            child.to_string(),
            Edge {
                parent: parent.to_string(),
                link: Link::Static(transform),
            },
        );
    }

    /// Puts every moving transform's samples in time order.
    pub fn sort(&mut self) {
        for edge in self.edges.values_mut() {
            if let Link::Dynamic(samples) = &mut edge.link {
                samples.sort();
            }
        }
    }

    /// True when the tree knows `frame`.
    pub fn has_frame(&self, frame: &str) -> bool {
        self.edges.contains_key(frame) || self.edges.values().any(|e| e.parent == frame)
    }

    /// Every frame the tree knows, sorted.
    pub fn frames(&self) -> Vec<String> {
        let mut set = BTreeSet::new();
        for (child, edge) in &self.edges {
            set.insert(child.clone());
            set.insert(edge.parent.clone());
        }
        set.into_iter().collect()
    }

    /// `frame` and its ancestors, nearest first.
    /// The frame at the top of `frame`'s chain of parents (`frame` itself
    /// when it has none).
    pub fn root_of<'a>(&'a self, frame: &'a str) -> &'a str {
        self.ancestors(frame).last().copied().unwrap_or(frame)
    }

    fn ancestors<'a>(&'a self, frame: &'a str) -> Vec<&'a str> {
        let mut chain = vec![frame];
        let mut at = frame;
        while let Some(edge) = self.edges.get(at) {
            if chain.len() >= MAX_CHAIN || chain.contains(&edge.parent.as_str()) {
                break;
            }
            at = &edge.parent;
            chain.push(at);
        }
        chain
    }

    /// The pose of `frame` in its ancestor `ancestor` at `t_s` (which is
    /// ignored by static links), whether any moving link was extrapolated,
    /// and whether every link was static.
    fn up_to(&self, frame: &str, ancestor: &str, t_s: f64) -> (Transform, bool, bool) {
        let mut pose = Transform::default();
        let mut extrapolated = false;
        let mut all_static = true;
        let mut at = frame;
        while at != ancestor {
            let Some(edge) = self.edges.get(at) else {
                break;
            };
            let link = match &edge.link {
                Link::Static(t) => *t,
                Link::Dynamic(samples) => {
                    all_static = false;
                    let (t, outside) = samples.at(t_s).unwrap_or_default();
                    extrapolated |= outside;
                    t
                }
            };
            pose = link.compose(&pose);
            at = &edge.parent;
        }
        (pose, extrapolated, all_static)
    }

    /// The mount of the laser frame `laser` on `base` when every link
    /// between them is fixed ([`Transform::to_mount`]); `None` when one
    /// moves, when they are not linked, or when the result is no mount.
    pub fn static_mount(&self, base: &str, laser: &str, t_s: f64) -> Option<Mount> {
        let (t, _, all_static) = self.lookup(base, laser, t_s).ok()?;
        if !all_static {
            return None;
        }
        t.to_mount()
    }

    /// The pose of `frame` in `target` at `t_s`, through their nearest
    /// common ancestor; whether a moving link lay outside its samples'
    /// span; whether every link on the way was static.
    pub fn lookup(
        &self,
        target: &str,
        frame: &str,
        t_s: f64,
    ) -> Result<(Transform, bool, bool), NoChain> {
        let from_frame = self.ancestors(frame);
        let from_target = self.ancestors(target);
        let common = from_frame
            .iter()
            .find(|f| from_target.contains(f))
            .ok_or_else(|| NoChain {
                frames_seen: self.frames(),
            })?;
        let (frame_in_common, e1, s1) = self.up_to(frame, common, t_s);
        let (target_in_common, e2, s2) = self.up_to(target, common, t_s);
        Ok((
            target_in_common.inverse().compose(&frame_in_common),
            e1 || e2,
            s1 && s2,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Quaternion, Vec3};

    fn at_x(x: f64) -> Transform {
        Transform {
            translation: Vec3 { x, y: 0.0, z: 0.0 },
            rotation: Quaternion::IDENTITY,
        }
    }

    #[test]
    fn a_chain_of_moving_frames_is_composed_and_interpolated() {
        let mut tree = TfTree::default();
        tree.add_dynamic("map", "odom", 0.0, at_x(10.0));
        tree.add_dynamic("map", "odom", 2.0, at_x(12.0));
        tree.add_dynamic("odom", "base_link", 0.0, at_x(0.0));
        tree.add_dynamic("odom", "base_link", 1.0, at_x(1.0));
        tree.add_static("base_link", "laser", at_x(0.25));
        tree.sort();
        let (t, outside, _) = tree.lookup("map", "laser", 0.5).unwrap();
        assert!((t.translation.x - (10.5 + 0.5 + 0.25)).abs() < 1e-12);
        assert!(!outside);
        let (t, outside, _) = tree.lookup("odom", "base_link", 3.0).unwrap();
        assert_eq!(t.translation.x, 1.0);
        assert!(outside);
        let (t, _, all_static) = tree.lookup("laser", "odom", 1.0).unwrap();
        assert!((t.translation.x + 1.25).abs() < 1e-12);
        assert!(!all_static);
    }

    #[test]
    fn unconnected_frames_name_the_frames_seen() {
        let mut tree = TfTree::default();
        tree.add_static("base_link", "laser", at_x(0.25));
        let err = tree.lookup("odom", "base_link", 0.0).unwrap_err();
        assert_eq!(err.frames_seen, ["base_link", "laser"]);
    }
}
