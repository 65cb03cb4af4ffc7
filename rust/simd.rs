//! The one SIMD switch: the level every run-time dispatch point runs at (the moment kernel
//! and its AVX-512 fast path in `quad`, the luminance sums, the renderer's rows).
//!
//! The level is the best this CPU has, unless the environment variable `PHOTOMOMENTS_SIMD`
//! caps it: `avx512` (x86-64-v4), `avx2` (x86-64-v3: AVX2 and FMA; `avx2+fma` too) or
//! `scalar` on x86_64, `neon` or `scalar` on aarch64; unset or empty, the best. It is read
//! once per process, at the first dispatch (the Python module reads it on import). An
//! unknown value, or a level this CPU does not have, is an error, never a silent fallback:
//! the point of the switch is to test a given path, and a run that asked for one and got
//! another would test the wrong thing. The Python module raises it as a ValueError on
//! import; in Rust, [`configured`] returns it and the dispatch points panic with it.

use std::sync::OnceLock;

/// The environment variable that caps the level.
pub const ENV: &str = "PHOTOMOMENTS_SIMD";

/// A SIMD level, lowest first. Only Scalar and the levels of the target architecture occur.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    Scalar,
    /// aarch64 (pulp's Neon).
    Neon,
    /// x86-64-v3: AVX2, FMA, BMI1/2, LZCNT (pulp's V3).
    Avx2,
    /// x86-64-v4: AVX-512 F, BW, CD, DQ, VL besides v3 (pulp's V4).
    Avx512,
}

impl Level {
    /// The name `simd_level()` reports.
    pub fn name(self) -> &'static str {
        match self {
            Level::Scalar => "scalar",
            Level::Neon => "neon",
            Level::Avx2 => "avx2+fma",
            Level::Avx512 => "avx512",
        }
    }

    /// The levels of this architecture, highest first, with the names `PHOTOMOMENTS_SIMD` takes.
    fn choices() -> &'static [(&'static str, Level)] {
        if cfg!(target_arch = "x86_64") {
            &[
                ("avx512", Level::Avx512),
                ("avx2", Level::Avx2),
                ("avx2+fma", Level::Avx2),
                ("scalar", Level::Scalar),
            ]
        } else if cfg!(target_arch = "aarch64") {
            &[("neon", Level::Neon), ("scalar", Level::Scalar)]
        } else {
            &[("scalar", Level::Scalar)]
        }
    }

    /// The levels this CPU runs, highest first.
    pub fn available() -> Vec<Level> {
        let best = detected();
        let mut out: Vec<Level> = Level::choices()
            .iter()
            .map(|&(_, l)| l)
            .filter(|&l| l <= best)
            .collect();
        out.dedup();
        out
    }
}

/// The best level of this CPU.
pub fn detected() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        match pulp::Arch::new() {
            #[allow(unreachable_patterns)]
            pulp::Arch::V4(_) => Level::Avx512,
            pulp::Arch::V3(_) => Level::Avx2,
            _ => Level::Scalar,
        }
    }
    #[cfg(target_arch = "aarch64")]
    {
        match pulp::Arch::new() {
            pulp::Arch::Neon(_) => Level::Neon,
            _ => Level::Scalar,
        }
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        Level::Scalar
    }
}

/// The level for the value of `PHOTOMOMENTS_SIMD` (None: unset) on a CPU whose best is `best`.
fn choose(value: Option<&str>, best: Level) -> Result<Level, String> {
    let value = match value.map(str::trim) {
        None | Some("") => return Ok(best),
        Some(v) => v,
    };
    let names: Vec<&str> = Level::choices()
        .iter()
        .map(|&(n, _)| n)
        .filter(|&n| n != "avx2+fma")
        .collect();
    let here: Vec<&str> = Level::choices()
        .iter()
        .filter(|&&(n, l)| l <= best && n != "avx2+fma")
        .map(|&(n, _)| n)
        .collect();
    match Level::choices().iter().find(|&&(n, _)| n.eq_ignore_ascii_case(value)) {
        None => Err(format!(
            "{ENV}={value:?} is not a SIMD level on {}: use one of {} (this CPU runs {}), or leave it unset for the best this CPU has ({})",
            std::env::consts::ARCH,
            names.join(", "),
            here.join(", "),
            best.name()
        )),
        Some(&(_, level)) if level > best => Err(format!(
            "{ENV}={value:?} asks for more than this CPU has: its best is {} (it runs {})",
            best.name(),
            here.join(", ")
        )),
        Some(&(_, level)) => Ok(level),
    }
}

/// The level of this process (the CPU's best, or `PHOTOMOMENTS_SIMD`'s), or why the
/// variable is wrong. Read once per process.
pub fn configured() -> Result<Level, &'static str> {
    static LEVEL: OnceLock<Result<Level, String>> = OnceLock::new();
    LEVEL
        .get_or_init(|| {
            let value = std::env::var_os(ENV).map(|v| v.to_string_lossy().into_owned());
            choose(value.as_deref(), detected())
        })
        .as_ref()
        .copied()
        .map_err(String::as_str)
}

/// The level every dispatch point runs at. Panics (with the message of [`configured`]) on a
/// wrong `PHOTOMOMENTS_SIMD`; the Python module checks it on import, so it never panics there.
pub fn level() -> Level {
    #[cfg(test)]
    if let Some(level) = testing::OVERRIDE.get() {
        return level;
    }
    configured().unwrap_or_else(|e| panic!("{e}"))
}

/// pulp's dispatcher at [`level`].
pub(crate) fn arch() -> pulp::Arch {
    #[cfg(target_arch = "x86_64")]
    {
        match level() {
            Level::Avx512 => pulp::Arch::new(),
            Level::Avx2 => pulp::x86::V3::try_new().map_or(pulp::Arch::Scalar, pulp::Arch::V3),
            _ => pulp::Arch::Scalar,
        }
    }
    #[cfg(target_arch = "aarch64")]
    {
        match level() {
            Level::Neon => pulp::Arch::new(),
            _ => pulp::Arch::Scalar,
        }
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        pulp::Arch::new()
    }
}

/// Unit tests run a closure at each level this CPU has, in this thread (a thread-local
/// override of the process's level; the dispatch points read it on the calling thread).
#[cfg(test)]
pub(crate) mod testing {
    use super::Level;
    use std::cell::Cell;

    thread_local! {
        pub(super) static OVERRIDE: Cell<Option<Level>> = const { Cell::new(None) };
    }

    /// `f(level)` at every level this CPU runs (at most the process's level).
    pub fn each_level(mut f: impl FnMut(Level)) {
        let cap = super::level();
        for level in Level::available().into_iter().filter(|&l| l <= cap) {
            OVERRIDE.set(Some(level));
            f(level);
            OVERRIDE.set(None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_variable_caps_the_level() {
        let best = detected();
        assert_eq!(choose(None, best), Ok(best));
        assert_eq!(choose(Some(""), best), Ok(best));
        assert_eq!(choose(Some("scalar"), best), Ok(Level::Scalar));
        assert_eq!(choose(Some(" Scalar "), best), Ok(Level::Scalar));
        if cfg!(target_arch = "x86_64") {
            assert_eq!(choose(Some("avx2"), Level::Avx512), Ok(Level::Avx2));
            assert_eq!(choose(Some("avx2+fma"), Level::Avx512), Ok(Level::Avx2));
            assert_eq!(choose(Some("avx512"), Level::Avx512), Ok(Level::Avx512));
            let e = choose(Some("avx512"), Level::Avx2).unwrap_err();
            assert!(
                e.contains("PHOTOMOMENTS_SIMD") && e.contains("its best is avx2+fma"),
                "{e}"
            );
        }
        let e = choose(Some("sse9"), best).unwrap_err();
        assert!(
            e.starts_with("PHOTOMOMENTS_SIMD=\"sse9\" is not a SIMD level") && e.contains("scalar"),
            "{e}"
        );
    }

    #[test]
    fn each_level_is_reported_and_at_most_the_cpus() {
        let mut seen = Vec::new();
        testing::each_level(|l| {
            assert_eq!(level(), l);
            seen.push(l);
        });
        assert_eq!(seen.last(), Some(&Level::Scalar));
        assert!(seen.iter().all(|&l| l <= detected()));
        assert_eq!(seen.first(), Some(&level()));
    }
}
