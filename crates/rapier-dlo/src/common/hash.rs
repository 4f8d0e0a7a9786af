//! FNV-1a, the one content hash: it ties a data set's sidecar to its CSV and fingerprints the
//! rope a data set or model came from. Stable across platforms and releases, unlike std's.

/// The 64-bit FNV-1a hash of `bytes`.
///
/// ```
/// use rapier_dlo::common::hash::fnv1a;
/// assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
/// assert_ne!(fnv1a(b"rope a"), fnv1a(b"rope b"));
/// ```
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}
