//! Which code runs the matrix products: chosen once per process from the CPU's features, or
//! forced with `ATARI_DQN_KERNELS=avx512|avx2|neon|portable` (tests and benchmarks).
//!
//! | path | CPUs | code |
//! |---|---|---|
//! | `avx512` | x86-64 with AVX-512F/BW (Zen 4, Sapphire Rapids, ...) | hand-written AVX-512 register tiles |
//! | `avx2` | x86-64 with AVX2 and FMA (x86-64-v3: Haswell and later, Zen) | the generic register tiles, compiled for AVX2+FMA |
//! | `neon` | aarch64 (Apple Silicon, Graviton, ...): NEON and FMA are baseline there | the generic register tiles, compiled for the baseline target |
//! | `portable` | any | the generic register tiles at the baseline target (SSE2 on x86-64), without fused multiply-adds |
//!
//! The generic tiles (`crate::gemm::tiles`) are plain Rust over fixed-size accumulator arrays,
//! which the compiler turns into vector registers; the `avx2` and `portable` paths that this
//! project's x86-64 machines test are the same source as the `neon` path, which differs only in
//! its tile sizes and in taking `f32::mul_add` as one instruction (as `avx2` does).

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::OnceLock;

use crate::QnetError;

/// The environment variable that forces a path.
pub const ENV_VAR: &str = "ATARI_DQN_KERNELS";

/// A matrix-product path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernels {
    Avx512,
    Avx2,
    Neon,
    Portable,
}

impl Kernels {
    pub const ALL: [Kernels; 4] =
        [Kernels::Avx512, Kernels::Avx2, Kernels::Neon, Kernels::Portable];

    pub fn name(self) -> &'static str {
        match self {
            Kernels::Avx512 => "avx512",
            Kernels::Avx2 => "avx2",
            Kernels::Neon => "neon",
            Kernels::Portable => "portable",
        }
    }

    pub fn from_name(name: &str) -> Option<Kernels> {
        Kernels::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether this CPU (and this build's target) can run the path.
    pub fn available(self) -> bool {
        match self {
            Kernels::Avx512 => crate::gemm::avx512_available(),
            Kernels::Avx2 => avx2_available(),
            Kernels::Neon => cfg!(target_arch = "aarch64"),
            Kernels::Portable => true,
        }
    }

    /// The paths this CPU can run, fastest first.
    pub fn available_paths() -> Vec<Kernels> {
        Kernels::ALL.into_iter().filter(|k| k.available()).collect()
    }

    /// The fastest path this CPU runs.
    pub fn detected() -> Kernels {
        Kernels::ALL.into_iter().find(|k| k.available()).unwrap_or(Kernels::Portable)
    }

    fn code(self) -> u8 {
        self as u8 + 1
    }

    fn from_code(code: u8) -> Option<Kernels> {
        Kernels::ALL.into_iter().find(|k| k.code() == code)
    }
}

impl std::fmt::Display for Kernels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static AVAILABLE: OnceLock<bool> = OnceLock::new();
        *AVAILABLE.get_or_init(|| {
            std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The path chosen at start-up: the forced one, or the detected one (`Err` when the variable
/// names a path this CPU lacks, or none).
fn configured() -> &'static Result<Kernels, String> {
    static CONFIGURED: OnceLock<Result<Kernels, String>> = OnceLock::new();
    CONFIGURED.get_or_init(|| match std::env::var(ENV_VAR) {
        Err(_) => Ok(Kernels::detected()),
        Ok(v) if v.is_empty() || v == "auto" => Ok(Kernels::detected()),
        Ok(v) => check(&v),
    })
}

fn check(name: &str) -> Result<Kernels, String> {
    let Some(k) = Kernels::from_name(name) else {
        return Err(format!(
            "{ENV_VAR}={name} names no path; choose one of avx512, avx2, neon, portable or auto"
        ));
    };
    if !k.available() {
        let have: Vec<&str> = Kernels::available_paths().iter().map(|k| k.name()).collect();
        return Err(format!(
            "{ENV_VAR}={name}: this CPU cannot run the {name} path; it runs {}",
            have.join(", ")
        ));
    }
    Ok(k)
}

/// 0 until [`set`] is called: then the path it chose.
static OVERRIDE: AtomicU8 = AtomicU8::new(0);

/// The path in use. Never one the CPU lacks: a bad `ATARI_DQN_KERNELS` makes [`select`] fail
/// (networks are not built), and the products themselves then use the detected path.
pub fn active() -> Kernels {
    if let Some(k) = Kernels::from_code(OVERRIDE.load(Ordering::Relaxed)) {
        return k;
    }
    match configured() {
        Ok(k) => *k,
        Err(_) => Kernels::detected(),
    }
}

/// The path for this process, or why `ATARI_DQN_KERNELS` cannot be honoured; networks call it
/// when they are built, so that a bad setting is an error before any work.
pub fn select() -> Result<Kernels, QnetError> {
    if let Some(k) = Kernels::from_code(OVERRIDE.load(Ordering::Relaxed)) {
        return Ok(k);
    }
    configured().clone().map_err(QnetError::Kernels)
}

/// Switches every later product of this process to `k` (benchmarks compare the paths in one
/// run); refused for a path the CPU lacks.
pub fn set(k: Kernels) -> Result<(), QnetError> {
    check(k.name()).map_err(QnetError::Kernels)?;
    OVERRIDE.store(k.code(), Ordering::Relaxed);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_missing_paths_are_refused() {
        for k in Kernels::ALL {
            assert_eq!(Kernels::from_name(k.name()), Some(k));
        }
        assert!(Kernels::Portable.available());
        assert_eq!(Kernels::available_paths()[0], Kernels::detected());
        let e = check("sse9").unwrap_err();
        assert!(e.contains("names no path"), "{e}");
        #[cfg(target_arch = "x86_64")]
        {
            let e = check("neon").unwrap_err();
            assert!(e.contains("cannot run the neon path") && e.contains("portable"), "{e}");
            assert!(set(Kernels::Neon).is_err());
        }
    }
}
