//! The checksums of a result folder's files on one core: FNV-1a 64 (the manifests' checksum
//! before XXH64, still used to check such folders) against XXH64 (the one written now), over
//! 12 MiB of a `trials.csv`-like text, about the size of one experiment's `trials.csv`.

use criterion::{criterion_main, Criterion, Throughput};
use deictic_experiments::checksum::{Fnv1a, Xxh64};
use std::hint::black_box;

/// Rows of `run,trial,class,steps,...` text, `len` bytes.
fn csv_like(len: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(len + 64);
    let mut i = 0u64;
    while out.len() < len {
        let row = format!(
            "{},{},{},{},1,7,{},0,0,0,0\n",
            i / 1000,
            i % 1000,
            i % 4,
            i % 30,
            i % 97
        );
        out.extend_from_slice(row.as_bytes());
        i += 1;
    }
    out.truncate(len);
    out
}

fn checksums(c: &mut Criterion) {
    let bytes = csv_like(12 << 20);
    let mut group = c.benchmark_group("checksum");
    group.throughput(Throughput::Bytes(bytes.len() as u64));
    group.sample_size(20);
    // In 64 KiB pieces, as the report's buffered reader hands them over.
    let in_pieces = |update: &mut dyn FnMut(&[u8])| {
        for piece in bytes.chunks(1 << 16) {
            update(black_box(piece));
        }
    };
    group.bench_function("fnv1a64", |b| {
        b.iter(|| {
            let mut h = Fnv1a::new();
            in_pieces(&mut |piece| h.update(piece));
            h.hex()
        })
    });
    group.bench_function("xxh64", |b| {
        b.iter(|| {
            let mut h = Xxh64::new();
            in_pieces(&mut |piece| h.update(piece));
            h.digest()
        })
    });
    group.finish();
}

mod group {
    criterion::criterion_group!(benches, super::checksums);
}

criterion_main!(group::benches);
