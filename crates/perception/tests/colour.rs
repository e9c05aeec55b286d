//! Colour names of shaded objects. The observations come from a model of the renderer kept
//! apart from `colour_name`: a Lambertian face of a palette albedo lit at a fraction k of full
//! light, plus a little white ambient light and sensor noise, as MuJoCo's and most renderers'
//! faces turned from the light are. The plain nearest-RGB rule (the lexicon's) is measured on
//! the same draws beside it, so the test also shows what the shading rule buys.

use coplan_core::lexicon::{nearest_colour, COLOURS};
use coplan_perception::colour_name;

/// splitmix64: the draws' own generator, seeded, apart from the code under test.
struct Draws(u64);

impl Draws {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn saturated(c: &[f64; 3]) -> bool {
    let (h, l) = (c[0].max(c[1]).max(c[2]), c[0].min(c[1]).min(c[2]));
    (h - l) / h > 0.4
}

/// A face of albedo `c` lit at k of full light, with ambient white `a` and noise of ±`n`.
fn shade(c: &[f64; 3], k: f64, a: f64, n: f64, r: &mut Draws) -> [f64; 3] {
    c.map(|v| (v * k + a + r.between(-n, n)).clamp(0.0, 255.0))
}

#[test]
fn palette_colours_name_themselves() {
    for (name, c) in COLOURS {
        assert_eq!(colour_name(*c), *name, "{c:?}");
    }
}

#[test]
fn shaded_coloured_faces_keep_their_name() {
    let mut r = Draws(34);
    let (mut ours, mut plain, mut n) = (0, 0, 0);
    let mut misses = Vec::new();
    for (name, c) in COLOURS.iter().filter(|(_, c)| saturated(c)) {
        for _ in 0..400 {
            let k = r.between(0.3, 1.0);
            let a = r.between(0.0, 8.0);
            let seen = shade(c, k, a, 3.0, &mut r);
            n += 1;
            if colour_name(seen) == *name {
                ours += 1;
            } else {
                misses.push((*name, colour_name(seen), seen.map(|v| v.round())));
            }
            plain += usize::from(nearest_colour(seen) == *name);
        }
    }
    let (ours, plain) = (ours as f64 / n as f64, plain as f64 / n as f64);
    eprintln!(
        "shaded faces named right: shading rule {ours:.3}, plain nearest RGB {plain:.3} of {n}"
    );
    assert!(
        ours >= 0.97,
        "{ours:.3}: {:?}",
        &misses[..misses.len().min(12)]
    );
    assert!(
        ours > plain + 0.2,
        "the shading rule {ours:.3} against plain {plain:.3}"
    );
}

/// Faces too dark to tell, and grey ones, are never given a hue they may not have.
#[test]
fn dark_and_grey_faces_are_not_given_a_hue() {
    let mut r = Draws(35);
    for _ in 0..2000 {
        let v = r.between(0.0, 255.0);
        let seen = [v, v, v].map(|x| (x + r.between(-4.0, 4.0)).clamp(0.0, 255.0));
        let name = colour_name(seen);
        assert!(
            ["black", "grey", "silver", "white"].contains(&name),
            "{seen:?} named {name}"
        );
        let dark = [
            r.between(0.0, 25.0),
            r.between(0.0, 25.0),
            r.between(0.0, 25.0),
        ];
        assert_eq!(colour_name(dark), "black", "{dark:?}");
    }
}
