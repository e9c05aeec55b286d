//! Random bits from the operating system, for tokens, tickets and file names.

use std::sync::atomic::{AtomicU64, Ordering};

/// 128 random bits, from the operating system (for tokens, tickets and file names).
pub fn random_u64() -> u64 {
    use std::io::Read;
    let mut b = [0u8; 8];
    if std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut b))
        .is_ok()
    {
        return u64::from_le_bytes(b);
    }
    // Not a Unix-like system: time and a counter, hashed (never used for the token itself,
    // which the CLI reads from the OS or the environment).
    static N: AtomicU64 = AtomicU64::new(0);
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    coplan_dialogue::fnv1a64(&format!("{t}-{}", N.fetch_add(1, Ordering::Relaxed)))
}
