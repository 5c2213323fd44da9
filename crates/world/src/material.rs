//! What surfaces are made of: remission, and how glass treats a beam.

use tomlread::{Check, Table};

/// Index into a world's materials ([`World::material`](crate::World::material)).
pub type MaterialIndex = u32;

/// A surface material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The name used in world files.
    pub name: String,
    /// Diffuse reflectivity at the scanner's wavelength (905 nm), 0..1;
    /// above 1 for retro-reflectors.
    pub remission: f64,
    /// Set for glass: how the pane treats a beam.
    pub glass: Option<Glass>,
    /// The share of the returned light that is specular, 0..1: a polished
    /// surface returns it only near the normal, so at grazing incidence it
    /// answers with its diffuse share `1 − specular` alone.
    pub specular: f64,
    /// A mirror's reflectance, 0..1 (0: not a mirror): the share of a beam
    /// it sends on, mirrored; the rest it absorbs.
    pub mirror: f64,
}

/// How a glass pane treats a beam: parameters only, the simulator turns them
/// into probabilities that depend on the angle of incidence.
///
/// The defaults ([`Glass::CLEAR`]) describe clean clear float glass: a
/// strong specular flash only within a few degrees of the normal, a faint
/// diffuse return from dust at any angle, and half of the light mirrored at
/// grazing incidence.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Glass {
    /// Probability of a return at normal incidence, 0..1 (default 0.9).
    pub return_at_normal: f64,
    /// Angular width of that specular return, degrees (default 8°).
    pub return_width_deg: f64,
    /// Probability of a return at any angle (dust, coatings), 0..1 (default 0.03).
    pub diffuse_return: f64,
    /// Share of the light not returned that is mirrored at grazing
    /// incidence, 0..1 (default 0.5); the rest passes through.
    pub mirror_at_grazing: f64,
}

impl Glass {
    /// Clean clear glass.
    pub const CLEAR: Glass = Glass {
        return_at_normal: 0.9,
        return_width_deg: 8.0,
        diffuse_return: 0.03,
        mirror_at_grazing: 0.5,
    };
}

impl Default for Glass {
    fn default() -> Glass {
        Glass::CLEAR
    }
}

/// The built-in palette: name, remission, glass, specular share (and
/// [`MIRRORS`] for the mirrors' reflectance).
/// Remissions are typical values at 905 nm for the surfaces a hospital or
/// office holds; specular shares are estimates of how glossy each is (the
/// polished and brushed ones from their look, not from a measurement).
const PALETTE: &[(&str, f64, Option<Glass>, f64)] = &[
    ("paint", 0.80, None, 0.02),
    ("dark_paint", 0.15, None, 0.05),
    ("concrete", 0.35, None, 0.0),
    ("wood", 0.45, None, 0.1),
    ("metal", 0.50, None, 0.3),
    ("brushed_steel", 0.55, None, 0.6),
    ("vinyl_floor", 0.45, None, 0.2),
    ("polished_floor", 0.40, None, 0.5),
    ("carpet", 0.25, None, 0.0),
    ("dark_rubber", 0.05, None, 0.0),
    ("plastic", 0.35, None, 0.1),
    ("black_plastic", 0.08, None, 0.2),
    ("white_plastic", 0.80, None, 0.1),
    ("fabric", 0.40, None, 0.0),
    ("dark_fabric", 0.04, None, 0.0),
    ("linen", 0.80, None, 0.0),
    ("cardboard", 0.60, None, 0.0),
    ("glass", 0.05, Some(Glass::CLEAR), 0.0),
    ("foliage", 0.45, None, 0.0),
    ("bark", 0.25, None, 0.0),
    ("skin", 0.50, None, 0.0),
    ("clothing", 0.35, None, 0.0),
    ("reflector", 2.5, None, 0.0),
    ("mirror", 0.02, None, 0.0),
];

/// The palette's mirrors and their reflectance at 905 nm: a silvered glass
/// mirror reflects about 90 % in the near infrared (aluminium and silver
/// coatings: 85–97 %).
const MIRRORS: &[(&str, f64)] = &[("mirror", 0.9)];

/// A world's materials: the palette, overridden or extended by the file's
/// `[materials.NAME]` tables.
#[derive(Clone, Debug)]
pub(crate) struct Materials {
    list: Vec<Material>,
}

impl Materials {
    /// The built-in palette alone.
    pub(crate) fn palette() -> Materials {
        let list = PALETTE
            .iter()
            .map(|&(name, remission, glass, specular)| Material {
                name: name.to_string(),
                remission,
                glass,
                specular,
                mirror: MIRRORS.iter().find(|m| m.0 == name).map_or(0.0, |m| m.1),
            })
            .collect();
        Materials { list }
    }

    /// The palette plus the `[materials]` table of a file, if any.
    pub(crate) fn read(top: &Table<'_>) -> Materials {
        let mut materials = Materials::palette();
        let Some(table) = top.opt_table("materials", "`materials`") else {
            return materials;
        };
        for (key, value) in table.entries() {
            let Some(entry) = value.table(format!("material `{}`", key.name)) else {
                continue;
            };
            if let Some(material) = read_material(key.name, &entry) {
                materials.insert(material);
            }
            entry.finish();
        }
        table.finish();
        materials
    }

    fn insert(&mut self, material: Material) {
        match self.list.iter_mut().find(|m| m.name == material.name) {
            Some(existing) => *existing = material,
            None => self.list.push(material),
        }
    }

    /// The index of a material by name.
    pub(crate) fn find(&self, name: &str) -> Option<MaterialIndex> {
        self.list
            .iter()
            .position(|m| m.name == name)
            .map(|i| i as MaterialIndex)
    }

    /// The index of a palette material (always present).
    pub(crate) fn builtin(&self, name: &str) -> MaterialIndex {
        self.find(name).unwrap_or(0)
    }

    /// The names, for "known materials" lists.
    pub(crate) fn names(&self) -> Vec<&str> {
        self.list.iter().map(|m| m.name.as_str()).collect()
    }

    pub(crate) fn into_vec(self) -> Vec<Material> {
        self.list
    }
}

fn read_material(name: &str, table: &Table<'_>) -> Option<Material> {
    if !valid_name(name) {
        table.error(format!(
            "material name `{name}` may only hold letters, digits, `_` and `-`"
        ));
    }
    let remission = table.req_f64("remission", Check::positive_at_most(100.0));
    let specular = table.f64_or("specular", 0.0, Check::range(0.0, 1.0));
    let mirror = table.f64_or("mirror", 0.0, Check::range(0.0, 1.0));
    let glass = table
        .opt_table("glass", format!("`glass` of material `{name}`"))
        .map(|g| {
            let unit = Check::range(0.0, 1.0);
            let d = Glass::CLEAR;
            let glass = Glass {
                return_at_normal: g.f64_or("return_at_normal", d.return_at_normal, unit),
                return_width_deg: g.f64_or(
                    "return_width_deg",
                    d.return_width_deg,
                    Check::positive_at_most(90.0),
                ),
                diffuse_return: g.f64_or("diffuse_return", d.diffuse_return, unit),
                mirror_at_grazing: g.f64_or("mirror_at_grazing", d.mirror_at_grazing, unit),
            };
            g.finish();
            glass
        });
    Some(Material {
        name: name.to_string(),
        remission: remission?,
        glass,
        specular,
        mirror,
    })
}

/// Whether a name (material or obstacle id) is made of letters, digits,
/// `_`, `-` and `.` only, and not empty.
pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_palette_has_glass_and_a_floor() {
        let p = Materials::palette();
        let glass = &p.list[p.find("glass").unwrap() as usize];
        assert_eq!(glass.glass, Some(Glass::CLEAR));
        assert!(p.find("vinyl_floor").is_some());
        assert!(p.list.iter().all(|m| m.remission > 0.0));
    }
}
