//! The checksums that a result folder's `manifest.json` records for its files: XXH64 (seed 0) for
//! files written now, written `xxh64:` and 16 hex digits, and FNV-1a 64 (16 bare hex digits) for
//! files written before XXH64 replaced it, which are still read and checked as they were.
//!
//! XXH64 follows the xxHash specification (Yann Collet, "xxHash fast digest algorithm", v0.1.1):
//! four lanes over 32-byte stripes, merged, then the tail and an avalanche. Its lanes are
//! independent, so a file is hashed at memory speed, where FNV-1a's one multiply per byte, each
//! waiting for the last, took a quarter of `deictic report`'s time (docs/performance.md). The
//! value printed is the one `xxhsum -H1 FILE` prints.

const PRIME_1: u64 = 0x9E37_79B1_85EB_CA87;
const PRIME_2: u64 = 0xC2B2_AE3D_27D4_EB4F;
const PRIME_3: u64 = 0x1656_67B1_9E37_79F9;
const PRIME_4: u64 = 0x85EB_CA77_C2B2_AE63;
const PRIME_5: u64 = 0x27D4_EB2F_1656_67C5;

/// The prefix of an XXH64 checksum in a manifest.
pub const XXH64_PREFIX: &str = "xxh64:";

/// A streaming XXH64 (seed 0): [`Xxh64::update`] with the bytes in pieces of any size, then
/// [`Xxh64::digest`] gives the hash of all of them.
#[derive(Clone, Debug)]
pub struct Xxh64 {
    lanes: [u64; 4],
    /// Bytes fed that do not yet fill a 32-byte stripe.
    pending: [u8; 32],
    n_pending: usize,
    total: u64,
}

impl Default for Xxh64 {
    fn default() -> Self {
        Self::new()
    }
}

#[inline(always)]
fn round(acc: u64, lane: u64) -> u64 {
    acc.wrapping_add(lane.wrapping_mul(PRIME_2))
        .rotate_left(31)
        .wrapping_mul(PRIME_1)
}

#[inline(always)]
fn merge(acc: u64, lane: u64) -> u64 {
    (acc ^ round(0, lane))
        .wrapping_mul(PRIME_1)
        .wrapping_add(PRIME_4)
}

#[inline(always)]
fn read_u64(bytes: &[u8]) -> u64 {
    u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes"))
}

impl Xxh64 {
    /// The hash state before any byte.
    pub fn new() -> Self {
        Self {
            lanes: [
                PRIME_1.wrapping_add(PRIME_2),
                PRIME_2,
                0,
                0u64.wrapping_sub(PRIME_1),
            ],
            pending: [0; 32],
            n_pending: 0,
            total: 0,
        }
    }

    #[inline(always)]
    fn stripe(&mut self, stripe: &[u8]) {
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            *lane = round(*lane, read_u64(&stripe[8 * i..]));
        }
    }

    /// Feeds the next `bytes`.
    pub fn update(&mut self, mut bytes: &[u8]) {
        self.total += bytes.len() as u64;
        if self.n_pending > 0 {
            let take = (32 - self.n_pending).min(bytes.len());
            self.pending[self.n_pending..self.n_pending + take].copy_from_slice(&bytes[..take]);
            self.n_pending += take;
            bytes = &bytes[take..];
            if self.n_pending < 32 {
                return;
            }
            let pending = self.pending;
            self.stripe(&pending);
            self.n_pending = 0;
        }
        let mut stripes = bytes.chunks_exact(32);
        for stripe in &mut stripes {
            self.stripe(stripe);
        }
        let rest = stripes.remainder();
        self.pending[..rest.len()].copy_from_slice(rest);
        self.n_pending = rest.len();
    }

    /// The hash of every byte fed so far.
    pub fn digest(&self) -> u64 {
        let [v1, v2, v3, v4] = self.lanes;
        let mut acc = if self.total >= 32 {
            let acc = v1
                .rotate_left(1)
                .wrapping_add(v2.rotate_left(7))
                .wrapping_add(v3.rotate_left(12))
                .wrapping_add(v4.rotate_left(18));
            merge(merge(merge(merge(acc, v1), v2), v3), v4)
        } else {
            PRIME_5
        };
        acc = acc.wrapping_add(self.total);
        let mut tail = &self.pending[..self.n_pending];
        while tail.len() >= 8 {
            acc = (acc ^ round(0, read_u64(tail)))
                .rotate_left(27)
                .wrapping_mul(PRIME_1)
                .wrapping_add(PRIME_4);
            tail = &tail[8..];
        }
        if tail.len() >= 4 {
            let lane = u32::from_le_bytes(tail[..4].try_into().expect("4 bytes")) as u64;
            acc = (acc ^ lane.wrapping_mul(PRIME_1))
                .rotate_left(23)
                .wrapping_mul(PRIME_2)
                .wrapping_add(PRIME_3);
            tail = &tail[4..];
        }
        for &b in tail {
            acc = (acc ^ (b as u64).wrapping_mul(PRIME_5))
                .rotate_left(11)
                .wrapping_mul(PRIME_1);
        }
        acc ^= acc >> 33;
        acc = acc.wrapping_mul(PRIME_2);
        acc ^= acc >> 29;
        acc = acc.wrapping_mul(PRIME_3);
        acc ^ acc >> 32
    }
}

/// The FNV-1a 64-bit hash, fed in pieces: the checksum of the manifests written before XXH64
/// replaced it (16 hex digits), with which such a folder's files are still checked. Also
/// `crate::output::Fnv1a`, where it was defined before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a {
    /// The hash of no bytes.
    pub fn new() -> Self {
        Self(crate::fingerprint::FNV_OFFSET)
    }

    /// Feeds `bytes` ([`crate::fingerprint::fnv1a64`], the one FNV-1a of the crate).
    pub fn update(&mut self, bytes: &[u8]) {
        self.0 = crate::fingerprint::fnv1a64(self.0, bytes);
    }

    /// The hash of the bytes fed so far, as 16 hex digits (an older manifest's checksum form).
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// A file's checksum as it is computed while the file is written or read: XXH64 for the
/// checksums written now, or FNV-1a 64 to check a file against a checksum written in that form.
#[derive(Clone, Debug)]
pub enum FileHash {
    /// XXH64, recorded as `xxh64:` and 16 hex digits.
    Xxh64(Xxh64),
    /// FNV-1a 64, recorded as 16 hex digits (manifests written before XXH64).
    Fnv1a(Fnv1a),
}

impl Default for FileHash {
    /// The checksum that is written now (XXH64).
    fn default() -> Self {
        FileHash::Xxh64(Xxh64::new())
    }
}

impl FileHash {
    /// The hash that produces a checksum of the form of `recorded` (FNV-1a for 16 bare hex
    /// digits, XXH64 otherwise), so that it can be compared with it.
    pub fn like(recorded: &str) -> Self {
        if recorded.starts_with(XXH64_PREFIX) {
            FileHash::default()
        } else {
            FileHash::Fnv1a(Fnv1a::new())
        }
    }

    /// Feeds the next `bytes`.
    #[inline]
    pub fn update(&mut self, bytes: &[u8]) {
        match self {
            FileHash::Xxh64(h) => h.update(bytes),
            FileHash::Fnv1a(h) => h.update(bytes),
        }
    }

    /// The checksum of the bytes fed so far, in its manifest form.
    pub fn hex(&self) -> String {
        match self {
            FileHash::Xxh64(h) => format!("{XXH64_PREFIX}{:016x}", h.digest()),
            FileHash::Fnv1a(h) => h.hex(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prefixes of 0, 7 × i mod 251 for i = 0, 1, …: the byte pattern of the known answers.
    fn pattern(n: usize) -> Vec<u8> {
        (0..n).map(|i| (i * 7 % 251) as u8).collect()
    }

    /// XXH64 (seed 0) of the prefixes of [`pattern`], from the reference implementation (the
    /// Python `xxhash` package 3, `xxhash.xxh64(data).hexdigest()`): every branch of the tail
    /// (8-, 4- and 1-byte pieces), lengths below, at and above one stripe, and many stripes.
    const KNOWN: [(usize, u64); 20] = [
        (0, 0xef46db3751d8e999),
        (1, 0xe934a84adb052768),
        (3, 0x9ff70a635a6209ab),
        (4, 0xae5acdc00a55ac41),
        (5, 0x8ad58ce18a6fd093),
        (7, 0xd734a6b26f3da63e),
        (8, 0x87116b3365b924eb),
        (9, 0x340667a92c4324ff),
        (12, 0x14b8433b9a14e611),
        (15, 0x02c53ab1e360882f),
        (16, 0xed1dd2fac0a31fbc),
        (31, 0x0f187c62b1e722b7),
        (32, 0x91b0cb0931a8c629),
        (33, 0x931b043cf8d65b94),
        (39, 0x61f942f4d6690189),
        (63, 0x575186c12dcebcfd),
        (64, 0xab64977b5af9d022),
        (65, 0x0c05311737aace2a),
        (100, 0xb7fe1d84b2f23a05),
        (1000, 0x023fd2ed1ff957d5),
    ];

    #[test]
    fn xxh64_gives_the_reference_implementations_values() {
        let bytes = pattern(1000);
        for (n, want) in KNOWN {
            let mut h = Xxh64::new();
            h.update(&bytes[..n]);
            assert_eq!(h.digest(), want, "{n} bytes");
        }
        let mut abc = Xxh64::new();
        abc.update(b"abc");
        assert_eq!(abc.digest(), 0x44bc2cf5ad770999);
    }

    #[test]
    fn xxh64_fed_in_pieces_of_any_size_is_the_hash_of_the_whole() {
        let bytes = pattern(1000);
        for piece in [1, 3, 7, 8, 13, 31, 32, 33, 64, 100, 999] {
            for (n, want) in KNOWN {
                let mut h = Xxh64::new();
                for chunk in bytes[..n].chunks(piece) {
                    h.update(chunk);
                }
                h.update(&[]);
                assert_eq!(h.digest(), want, "{n} bytes in pieces of {piece}");
            }
        }
    }

    #[test]
    fn a_recorded_checksum_picks_the_hash_of_its_form() {
        let bytes = pattern(100);
        let mut written = FileHash::default();
        written.update(&bytes);
        let xxh = written.hex();
        assert_eq!(xxh, "xxh64:b7fe1d84b2f23a05");
        let mut again = FileHash::like(&xxh);
        again.update(&bytes);
        assert_eq!(again.hex(), xxh);

        let mut fnv = Fnv1a::new();
        fnv.update(&bytes);
        let old = fnv.hex();
        assert_eq!(old.len(), 16);
        let mut check = FileHash::like(&old);
        check.update(&bytes);
        assert_eq!(
            check.hex(),
            old,
            "a bare 16-digit checksum is checked as FNV-1a"
        );
        assert_ne!(check.hex(), xxh);
    }
}
