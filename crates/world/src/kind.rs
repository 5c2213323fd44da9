//! What an obstacle is.

use std::fmt;

/// What an obstacle is: the `kind` of an `[[obstacle]]` in a world file.
///
/// [`Kind::as_str`] gives the name used in files, reports and OBJ exports;
/// serde writes and reads the same name.
#[derive(
    Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(into = "&'static str", try_from = "String")]
pub enum Kind {
    /// A polyline wall with a height and thickness, possibly with doorways.
    Wall,
    /// A door leaf (or two) in a wall's doorway, open or closed.
    Door,
    /// A door's knob (both faces), an obstacle of its own.
    Doorknob,
    /// Glass panes, optionally between pillars and above a gap.
    GlassWall,
    /// A free-standing square or round pillar.
    Pillar,
    /// A rail at about 0.9 m, on posts.
    Handrail,
    /// A table top on legs, a pedestal, or a cantilever (over-bed) base.
    Table,
    /// A wall-mounted drinking fountain with knee clearance below.
    WaterFountain,
    /// A slender pole on a low, castored, multi-leg base.
    IvPole,
    /// A cart: corner posts and shelves, open sides.
    Cart,
    /// A wastebasket.
    Wastebasket,
    /// A box standing on the floor.
    Box,
    /// A person, standing or walking a path.
    Person,
    /// A hole in the floor (a stairwell): the pit below it belongs to it.
    DropOff,
    /// Generic cuboids placed freely.
    Cuboid,
    /// Generic cylinders placed freely.
    Cylinder,
    /// Generic spheres placed freely.
    Sphere,
    /// Generic capsules placed freely.
    Capsule,
    /// A ceiling slab over a rectangle.
    Ceiling,
    /// A sign hanging on two cables.
    Sign,
    /// A cable (or rod) between two points in space.
    Cable,
    /// A triangle mesh from an OBJ or STL file.
    Mesh,
    /// A patch of floor over the ground floor (`[[floor]]`): a level, a
    /// ramp, a step, a threshold. Its hazards are its steps and side
    /// drops, and its surface where too steep for the robot.
    Floor,
}

impl Kind {
    /// Every kind, in the order reports list them.
    pub const ALL: [Kind; 23] = [
        Kind::Wall,
        Kind::Door,
        Kind::Doorknob,
        Kind::GlassWall,
        Kind::Pillar,
        Kind::Handrail,
        Kind::Table,
        Kind::WaterFountain,
        Kind::IvPole,
        Kind::Cart,
        Kind::Wastebasket,
        Kind::Box,
        Kind::Person,
        Kind::DropOff,
        Kind::Cuboid,
        Kind::Cylinder,
        Kind::Sphere,
        Kind::Capsule,
        Kind::Ceiling,
        Kind::Sign,
        Kind::Cable,
        Kind::Mesh,
        Kind::Floor,
    ];

    /// The snake_case name used in world files.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Wall => "wall",
            Kind::Door => "door",
            Kind::Doorknob => "doorknob",
            Kind::GlassWall => "glass_wall",
            Kind::Pillar => "pillar",
            Kind::Handrail => "handrail",
            Kind::Table => "table",
            Kind::WaterFountain => "water_fountain",
            Kind::IvPole => "iv_pole",
            Kind::Cart => "cart",
            Kind::Wastebasket => "wastebasket",
            Kind::Box => "box",
            Kind::Person => "person",
            Kind::DropOff => "drop_off",
            Kind::Cuboid => "cuboid",
            Kind::Cylinder => "cylinder",
            Kind::Sphere => "sphere",
            Kind::Capsule => "capsule",
            Kind::Ceiling => "ceiling",
            Kind::Sign => "sign",
            Kind::Cable => "cable",
            Kind::Mesh => "mesh",
            Kind::Floor => "floor",
        }
    }

    /// The kind with this file name, if any.
    pub fn from_name(name: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl From<Kind> for &'static str {
    fn from(kind: Kind) -> &'static str {
        kind.as_str()
    }
}

impl TryFrom<String> for Kind {
    type Error = String;
    fn try_from(name: String) -> Result<Kind, String> {
        Kind::from_name(&name).ok_or_else(|| format!("`{name}` is not a kind of obstacle"))
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for kind in Kind::ALL {
            assert_eq!(Kind::from_name(kind.as_str()), Some(kind));
        }
        assert_eq!(Kind::from_name("glass_wall"), Some(Kind::GlassWall));
        assert_eq!(Kind::from_name("Wall"), None);
    }

    #[test]
    fn serde_uses_the_file_names() {
        for kind in Kind::ALL {
            let json = serde_json::to_string(&kind).unwrap();
            assert_eq!(json, format!("\"{}\"", kind.as_str()));
            assert_eq!(serde_json::from_str::<Kind>(&json).unwrap(), kind);
        }
        assert_eq!(
            serde_json::to_string(&Kind::WaterFountain).unwrap(),
            "\"water_fountain\""
        );
        assert!(serde_json::from_str::<Kind>("\"Wall\"").is_err());
    }
}
