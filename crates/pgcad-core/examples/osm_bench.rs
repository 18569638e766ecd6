//! Time the PBF reader on the demo extract: `cargo run --release --example osm_bench`.
use std::time::Instant;

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/pgcad/data/helsinki_center.osm.pbf"
    );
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
