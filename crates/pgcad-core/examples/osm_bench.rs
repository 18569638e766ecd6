//! Time the PBF reader on the demo extract, or on the file given:
//! `cargo run --release --example osm_bench [FILE.osm.pbf]` (run it under
//! `/usr/bin/time -v` for the reader's peak memory).
use std::time::Instant;

fn main() {
    let demo = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/pgcad/data/helsinki_center.osm.pbf"
    );
    let arg = std::env::args().nth(1);
    let path = arg.as_deref().unwrap_or(demo);
    for _ in 0..3 {
        let t = Instant::now();
        let mut n = 0u64;
        osmpbf::ElementReader::from_path(path)
            .unwrap()
            .for_each(|_| n += 1)
            .unwrap();
        let t1 = t.elapsed();
        let t = Instant::now();
        let x = pgcad_core::osm::read_pbf(
            path,
            &["building", "building:part", "highway", "place"],
            None,
        )
        .unwrap();
        println!(
            "one decode pass {:?} ({n} elements); read_pbf {:?} ({} features)",
            t1,
            t.elapsed(),
            x.kind.len()
        );
    }
}
