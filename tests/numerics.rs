//! Results that must not move when the numerics are reorganised: every method's
//! evaluator against values recorded from the per-direction implementation (before the
//! per-texel prepare step), and the random streams behind the procedural maps and the
//! jitter of the supersampled ground truth against recorded fingerprints.
//!
//! `tests/data/evaluators.txt` was written by `evaluators_match_the_recorded_values` with
//! `NDFSCOPE_RECORD=1` on the version in which every evaluation redid the texel's work.
//! It holds each texel's parameters, so a change of a bake does not change this test.
//! The engines' rules and fit came later: their blocks were recorded from their first
//! version (the earlier blocks were rewritten unchanged, bit for bit). sh-colour's and
//! lean-colour's blocks were recorded again when their diffuse terms changed (issue 29:
//! sh's own term plus the band-2 covariance; the colour-weighted slope Gaussian, 23
//! parameters); every other block is as it was. vmf-aniso's blocks were recorded from
//! its first version (issue 29) and appended; every other block is as it was.

use glam::Vec3;
use ndfscope_core::map::{self, procedural::BUILTINS};
use ndfscope_core::methods::{METHODS, MethodSettings};
use ndfscope_core::render::{self, Prepared, Rng};
use ndfscope_core::{lobes::Shading, render::Perspective};
use std::fmt::Write as _;
use std::path::PathBuf;

fn data_file() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/evaluators.txt")
}

/// FNV-1a over 64-bit words.
fn fnv(words: impl IntoIterator<Item = u64>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for w in words {
        for b in w.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

fn bits(v: &[f32]) -> impl Iterator<Item = u64> + '_ {
    v.iter().map(|x| x.to_bits() as u64)
}

/// Blurs the inspector and the tests use: none, the inspector's at grid 128, a wide one.
const BLURS: [f32; 3] = [0.0, 2.0 / (128.0 * 128.0), 0.01];
const ALPHAS: [f32; 2] = [8.0, 256.0];

/// The texels (level, x, y) of the 64x64 `bumps` surface whose parameters are recorded.
const TEXELS: [(usize, usize, usize); 6] = [
    (0, 5, 7),
    (1, 10, 3),
    (2, 4, 9),
    (3, 1, 2),
    (4, 3, 0),
    (6, 0, 0),
];

fn directions() -> Vec<Vec3> {
    let mut d = ndfscope_core::lobes::quadrature::fibonacci_sphere(12);
    d.push(Vec3::Z);
    d.push(Shading::default().h());
    d.push(Vec3::new(0.2, -0.1, 1.0).normalize());
    d
}

/// One evaluation record: the direction's bits, then specular, diffuse and ndf at each blur.
fn record_line(ev: &dyn ndfscope_core::methods::Evaluator, p: &[f32], d: Vec3) -> Vec<u32> {
    let mut v = vec![d.x.to_bits(), d.y.to_bits(), d.z.to_bits()];
    v.push(ev.specular(p, d).to_bits());
    v.push(ev.diffuse(p, d).to_bits());
    for b in BLURS {
        v.push(ev.ndf(p, d, b).to_bits());
    }
    v
}

fn hex(v: &[u32]) -> String {
    v.iter()
        .map(|x| format!("{x:08x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The settings the values were recorded at: the defaults, but vmf at K = 4 (its default
/// then).
fn recorded_settings() -> MethodSettings {
    let mut settings = MethodSettings::default();
    settings.set(&ndfscope_core::methods::vmf::VMF_LOBES, 4);
    settings
}

fn record() -> String {
    let surface = map::builtin("bumps", 64, 64).unwrap();
    let prepared = Prepared::new(surface);
    let settings = recorded_settings();
    let mut out = String::from(
        "# T <method> <alpha bits> <parameter bits...>, then per direction\n\
         # D <x y z bits> <specular> <diffuse> <ndf at each blur of tests/numerics.rs>\n",
    );
    for e in METHODS {
        let method = e.build(&settings);
        let baked = prepared.bake(method.clone(), &|_| {});
        let c = baked.channels();
        let mut texels: Vec<Vec<f32>> = Vec::new();
        for &(k, x, y) in &TEXELS {
            let mut p = vec![0.0f32; c];
            baked.params(k, x, y, &mut p);
            texels.push(p);
        }
        if method.linear() {
            // An interpolated texel, as the perspective view evaluates.
            let (mut a, mut b) = (vec![0.0f32; c], vec![0.0f32; c]);
            baked.params(2, 4, 9, &mut a);
            baked.params(2, 5, 9, &mut b);
            texels.push(a.iter().zip(&b).map(|(a, b)| 0.3 * a + 0.7 * b).collect());
        }
        for alpha in ALPHAS {
            let ev = method.evaluator(alpha);
            for p in &texels {
                let mut head = vec![alpha.to_bits()];
                head.extend(p.iter().map(|x| x.to_bits()));
                writeln!(out, "T {} {}", e.id(), hex(&head)).unwrap();
                for d in directions() {
                    writeln!(out, "D {}", hex(&record_line(ev.as_ref(), p, d))).unwrap();
                }
            }
        }
    }
    out
}

fn parse_hex(s: &str) -> Vec<u32> {
    s.split_whitespace()
        .map(|w| u32::from_str_radix(w, 16).expect("hex word"))
        .collect()
}

#[test]
fn evaluators_match_the_recorded_values() {
    if std::env::var_os("NDFSCOPE_RECORD").is_some() {
        let path = data_file();
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, record()).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let text = std::fs::read_to_string(data_file()).expect("tests/data/evaluators.txt");
    // Blocks: a texel (method, alpha, parameters) and its recorded directions.
    let mut blocks: Vec<(String, f32, Vec<f32>, Vec<Vec<u32>>)> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        if let Some(rest) = line.strip_prefix("T ") {
            let (id, words) = rest.split_once(' ').unwrap();
            let words = parse_hex(words);
            let p = words[1..].iter().map(|&w| f32::from_bits(w)).collect();
            blocks.push((id.to_string(), f32::from_bits(words[0]), p, Vec::new()));
        } else if let Some(rest) = line.strip_prefix("D ") {
            blocks.last_mut().unwrap().3.push(parse_hex(rest));
        }
    }
    let settings = recorded_settings();
    let (mut compared, mut identical, mut worst) = (0usize, 0usize, 0.0f64);
    let mut seen = std::collections::BTreeSet::new();
    for (id, alpha, p, dirs) in &blocks {
        // A method absent from this build (the test method without its feature) is skipped.
        let Some(entry) = METHODS.iter().find(|e| e.id() == id) else {
            continue;
        };
        seen.insert(id.clone());
        let method = entry.build(&settings);
        assert_eq!(p.len(), method.channels(), "{id}: recorded parameters");
        let ev = method.evaluator(*alpha);
        // One preparation for every direction and blur, in turn (what the inspector does,
        // and what the kept per-blur work must survive), and one per evaluation.
        let texel = ev.prepare(p);
        for want in dirs {
            let d = Vec3::new(
                f32::from_bits(want[0]),
                f32::from_bits(want[1]),
                f32::from_bits(want[2]),
            );
            let mut prepared = vec![texel.specular(d), texel.diffuse(d)];
            prepared.extend(BLURS.map(|b| texel.ndf(d, b)));
            let single: Vec<f32> = record_line(ev.as_ref(), p, d)[3..]
                .iter()
                .map(|&w| f32::from_bits(w))
                .collect();
            for got in [prepared, single] {
                for (i, (&g, &w)) in got.iter().zip(&want[3..]).enumerate() {
                    let w = f32::from_bits(w);
                    compared += 1;
                    if g.to_bits() == w.to_bits() {
                        identical += 1;
                        continue;
                    }
                    // f32 rounding: a few units in the last place of the larger value.
                    let err = (g as f64 - w as f64).abs() / (w.abs().max(g.abs()) as f64);
                    worst = worst.max(err);
                    assert!(
                        err <= 1e-6,
                        "{id}: {} at {d} of {p:?}: {g} now, {w} recorded",
                        ["specular", "diffuse", "ndf", "ndf", "ndf"][i]
                    );
                }
            }
        }
    }
    for e in METHODS {
        assert!(seen.contains(e.id()), "{} has no recorded values", e.id());
    }
    println!("{compared} values, {identical} bit-identical, worst relative difference {worst:.2e}");
    assert!(compared > 1000);
}

/// The first outputs of the renderer's jitter stream for a few seeds.
fn jitter_fingerprint() -> u64 {
    let mut words = Vec::new();
    for seed in [0u64, 1, 7, 0x1234_5678_9abc_def0] {
        let mut r = Rng::new(seed);
        for _ in 0..8 {
            words.push(r.next_u64());
        }
        words.extend(bits(&[r.next_f32(), r.next_f32()]));
        let mut pts = Vec::new();
        render::stratified_samples(16, &mut r, &mut pts);
        for q in pts {
            words.extend(bits(&[q.x, q.y]));
        }
    }
    fnv(words)
}

/// The supersampled ground truth of a small view (its jitter comes from the stream).
fn supersampled_fingerprint() -> u64 {
    let p = Prepared::new(map::builtin("flakes", 48, 40).unwrap());
    let cam = Perspective {
        width: 24,
        height: 16,
        ..Default::default()
    };
    let img = render::supersampled_perspective(&p, &Shading::default(), &cam, 8, 99);
    fnv(bits(&img.data))
}

/// Every builtin surface at a non-square size: normals and colours.
fn builtins_fingerprint() -> Vec<(String, u64)> {
    BUILTINS
        .iter()
        .map(|b| {
            let s = map::builtin(b.name, 96, 64).unwrap();
            let mut words: Vec<u64> = s
                .normals
                .normals
                .iter()
                .flat_map(|n| bits(&n.to_array()).collect::<Vec<_>>())
                .collect();
            if let Some(c) = &s.albedo {
                words.extend(
                    c.texels
                        .iter()
                        .flat_map(|t| bits(&t.to_array()).collect::<Vec<_>>()),
                );
            }
            (b.name.to_string(), fnv(words))
        })
        .collect()
}

/// Recorded with the generators as they were before they became one (`ndfscope_core::rng`).
#[test]
fn random_streams_are_unchanged() {
    assert_eq!(jitter_fingerprint(), 0x8347_a4d1_2061_49f9, "jitter stream");
    assert_eq!(
        supersampled_fingerprint(),
        0xbc80_bade_685b_2da4,
        "supersampled ground truth"
    );
    let want = [
        ("tiles", 0xc22a_1835_4269_fd4d),
        ("vgrooves", 0x5002_8c05_9153_6325),
        // Added after the others: every normal (0, 0, 1), so no random stream.
        ("flat", 0xe674_2acf_24ec_a325),
        ("bumps", 0x5238_3a4e_403d_09ad),
        ("scratches", 0x4a2c_01e0_c491_b5cd),
        ("flakes", 0xaf95_d728_e711_e724),
        // Added for issue 29's relief builtins, recorded from their first version.
        ("bevels", 0x2220_6350_cc5b_1175),
        ("rings", 0x1850_6e43_51d1_d6ba),
        ("stripes", 0xb7b9_d771_b7f9_a842),
        ("brushed", 0x168c_b4d2_963f_2127),
    ];
    let got = builtins_fingerprint();
    assert_eq!(got.len(), want.len(), "builtins: {got:?}");
    for ((name, h), (wn, wh)) in got.iter().zip(want) {
        assert_eq!((name.as_str(), *h), (wn, wh), "builtin {name}");
    }
}
