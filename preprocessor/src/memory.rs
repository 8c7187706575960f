//! The memory a mesh will need, estimated from its input before anything is allocated, and
//! the limit it is held to (a model that cannot fit is refused with its key, not killed by
//! the allocator after minutes).
//!
//! Estimate: [`BYTES_PER_UNKNOWN`] per nodal coordinate. It is the peak resident memory of
//! `icada run` on the HMMWV-profile tire measured per unknown, with 12 coordinates per
//! plate node (r, r_x, r_y, r_z):
//! - 90 × 24 (24,840 unknowns): 0.96 GB, 38.6 kB each;
//! - 180 × 48 (105,840 unknowns): 3.7 GB, 35 kB each.
//!
//! That peak holds the element blocks, the sparse pattern, the LDLᵀ factor with its fill
//! and the integrator's vectors. It grows a little less than linearly. Beams and plates use
//! the same figure, which is conservative for them (fewer neighbours per node).
//!
//! The limit is 80 % of the machine's physical memory (`/proc/meminfo`; 16 GiB when it
//! cannot be read) unless [`set_limit`] gives one (the CLI's `--max-memory`).

use std::sync::atomic::{AtomicU64, Ordering};

/// Peak resident bytes per nodal coordinate (module doc).
pub const BYTES_PER_UNKNOWN: f64 = 40e3;

/// Fallback limit when the machine's memory is unknown.
const FALLBACK_LIMIT: u64 = 16 << 30;

static LIMIT: AtomicU64 = AtomicU64::new(0);

/// Sets the memory limit (bytes) for the rest of the process; 0 restores the default.
pub fn set_limit(bytes: u64) {
    LIMIT.store(bytes, Ordering::Relaxed);
}

/// The limit in force (bytes) and where it comes from.
pub fn limit() -> (u64, &'static str) {
    match LIMIT.load(Ordering::Relaxed) {
        0 => match physical_memory() {
            Some(total) => (total / 5 * 4, "80 % of this machine's memory"),
            None => (
                FALLBACK_LIMIT,
                "the default when the machine's memory is unknown",
            ),
        },
        set => (set, "--max-memory"),
    }
}

/// MemTotal of /proc/meminfo (bytes).
fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Bytes as "4.8 TB", "960 MB".
pub fn human(bytes: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{value:.0} {}", units[unit])
    } else {
        format!("{value:.1} {}", units[unit])
    }
}

/// Parses a size: bytes, or a number with k, M, G, T (powers of 1000) or Ki, Mi, Gi, Ti
/// (powers of 1024), optionally followed by B: "512M", "1.5GB", "24GiB".
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let t = t.strip_suffix('B').unwrap_or(t);
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let factor: f64 = match unit {
        "" => 1.0,
        "k" | "K" => 1e3,
        "M" => 1e6,
        "G" => 1e9,
        "T" => 1e12,
        "Ki" => 1024.0,
        "Mi" => 1024f64.powi(2),
        "Gi" => 1024f64.powi(3),
        "Ti" => 1024f64.powi(4),
        _ => {
            return Err(format!(
                "`{text}`: the unit is one of k, M, G, T, Ki, Mi, Gi, Ti"
            ))
        }
    };
    let value: f64 = number
        .parse()
        .map_err(|_| format!("`{text}` is not a size (e.g. 512M, 8G, 24GiB)"))?;
    let bytes = value * factor;
    if !(1.0..1.8e19).contains(&bytes) {
        return Err(format!("`{text}` is not a positive size"));
    }
    Ok(bytes as u64)
}

/// Refuses a mesh of `unknowns` nodal coordinates that cannot fit under the limit; the
/// message says what it needs and what the limit is (the caller adds the key).
pub fn check_unknowns(what: &str, unknowns: f64) -> Result<(), String> {
    let need = unknowns * BYTES_PER_UNKNOWN;
    let (limit, source) = limit();
    if need <= limit as f64 {
        return Ok(());
    }
    Err(format!(
        "{what} has {unknowns:.3e} nodal coordinates and needs about {} (~{} each), above the memory limit of {} ({source}); use a coarser mesh, or --max-memory SIZE to change the limit",
        human(need),
        human(BYTES_PER_UNKNOWN),
        human(limit as f64)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_decimal_and_binary_units() {
        assert_eq!(parse_size("512M"), Ok(512_000_000));
        assert_eq!(parse_size("1.5GB"), Ok(1_500_000_000));
        assert_eq!(parse_size("24GiB"), Ok(24 << 30));
        assert_eq!(parse_size("4096"), Ok(4096));
        assert!(parse_size("8X").unwrap_err().contains("the unit is one of"));
        assert!(parse_size("-1G").is_err());
        assert!(parse_size("G").is_err());
        assert!(parse_size("0").is_err());
    }

    #[test]
    fn sizes_read_in_si_units() {
        assert_eq!(human(960e6), "960.0 MB");
        assert_eq!(human(4.8e12), "4.8 TB");
        assert_eq!(human(12.0), "12 B");
    }
}
