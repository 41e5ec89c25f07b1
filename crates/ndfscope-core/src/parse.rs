//! Parsers of the small values users type: vectors ("X,Y,Z"), sizes ("WxH") and texel
//! coordinates ("I,J"). One place for the command line, built-in map names and the app;
//! fuzzed (fuzz/fuzz_targets/parse.rs). Errors are one sentence naming the input.

use glam::{Vec2, Vec3};

/// `n` comma-separated finite numbers.
pub fn floats(s: &str, n: usize) -> Result<Vec<f32>, String> {
    let v: Result<Vec<f32>, _> = s.split(',').map(|t| t.trim().parse::<f32>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(format!("expected {n} comma-separated numbers, got '{s}'")),
    }
}

/// "X,Y,Z".
pub fn vec3(s: &str) -> Result<Vec3, String> {
    floats(s, 3).map(|v| Vec3::new(v[0], v[1], v[2]))
}

/// "X,Y".
pub fn vec2(s: &str) -> Result<Vec2, String> {
    floats(s, 2).map(|v| Vec2::new(v[0], v[1]))
}

/// "WxH" (or "W" for a square), both at least 1.
pub fn size(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("expected WxH (e.g. 512x320), got '{s}'");
    let (w, h) = match s.split_once(['x', 'X']) {
        Some((w, h)) => (w.trim(), h.trim()),
        None => (s.trim(), s.trim()),
    };
    let w: usize = w.parse().map_err(|_| bad())?;
    let h: usize = h.parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

/// "I,J": two whole numbers.
pub fn usize2(s: &str) -> Result<(usize, usize), String> {
    let v: Vec<_> = s.split(',').map(|t| t.trim().parse::<usize>()).collect();
    match v.as_slice() {
        [Ok(a), Ok(b)] => Ok((*a, *b)),
        _ => Err(format!("expected I,J (two whole numbers), got '{s}'")),
    }
}

/// `parse` (by `name()`, trimmed, any case; the error names the known ones) and
/// `FromStr` of an enum with `ALL` and `name()`.
macro_rules! named_enum_parse {
    ($t:ty, $what:literal) => {
        impl $t {
            /// Parses one of the names of `ALL`.
            pub fn parse(s: &str) -> crate::Result<Self> {
                let t = s.trim().to_ascii_lowercase();
                <$t>::ALL
                    .into_iter()
                    .find(|l| l.name() == t)
                    .ok_or_else(|| {
                        let known: Vec<_> = <$t>::ALL.iter().map(|l| l.name()).collect();
                        crate::Error::invalid(format!(
                            concat!("unknown ", $what, " '{}' (known: {})"),
                            s,
                            known.join(", ")
                        ))
                    })
            }
        }

        impl std::str::FromStr for $t {
            type Err = crate::Error;
            fn from_str(s: &str) -> crate::Result<Self> {
                <$t>::parse(s)
            }
        }
    };
}
pub(crate) use named_enum_parse;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_refuses() {
        assert_eq!(vec3("-0.5, 0.3,0.8").unwrap(), Vec3::new(-0.5, 0.3, 0.8));
        assert!(vec3("1,2").is_err());
        assert!(vec3("1,2,nan").is_err());
        assert!(vec2("1,inf").is_err());
        assert_eq!(size("512x320").unwrap(), (512, 320));
        assert_eq!(size("64").unwrap(), (64, 64));
        assert!(size("0x4").is_err());
        assert!(size("4x").is_err());
        assert_eq!(usize2("3, 4").unwrap(), (3, 4));
        assert!(usize2("-1,2").is_err());
    }
}
