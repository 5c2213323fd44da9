//! Colours and the arithmetic the figures do on them.

/// A colour: red, green, blue, alpha (straight, not premultiplied), 0–255.
/// Opaque palette colours come out in the PNG byte for byte.
pub type Rgba8 = [u8; 4];

/// Linear mix of two colours, `f` in 0–1 (0 gives `a`, 1 gives `b`),
/// each channel rounded to the nearest value.
pub fn mix(a: Rgba8, b: Rgba8, f: f32) -> Rgba8 {
    let f = f.clamp(0.0, 1.0);
    std::array::from_fn(|i| {
        (f32::from(a[i]) + (f32::from(b[i]) - f32::from(a[i])) * f).round() as u8
    })
}

/// The same colour with its alpha scaled by `f` (0–1).
pub fn fade(c: Rgba8, f: f32) -> Rgba8 {
    [
        c[0],
        c[1],
        c[2],
        (f32::from(c[3]) * f.clamp(0.0, 1.0)).round() as u8,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mix_runs_from_the_first_colour_to_the_second_and_rounds() {
        let (a, b) = ([0, 100, 255, 255], [10, 0, 255, 55]);
        assert_eq!(mix(a, b, 0.0), a);
        assert_eq!(mix(a, b, 1.0), b);
        assert_eq!(mix(a, b, 0.25), [3, 75, 255, 205]);
        // Outside 0–1 the ends are kept.
        assert_eq!(mix(a, b, -2.0), a);
        assert_eq!(mix(a, b, 9.0), b);
    }

    #[test]
    fn fading_scales_only_the_alpha() {
        assert_eq!(fade([10, 20, 30, 200], 0.25), [10, 20, 30, 50]);
        assert_eq!(fade([10, 20, 30, 200], 3.0), [10, 20, 30, 200]);
        assert_eq!(fade([10, 20, 30, 200], -1.0), [10, 20, 30, 0]);
    }
}
