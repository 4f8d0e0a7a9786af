//! The benchmark's outputs from the harness: the library's two tables and the two heat maps,
//! each cell coloured.

use crate::common;

use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::benchmark::{BenchmarkSpec, Shard, run_benchmark, write_outputs};

#[test]
fn the_benchmark_writes_its_tables_and_two_heat_maps() {
    let mut spec = BenchmarkSpec::quick(common::shipped_scene("task1_fixed_target.ron"))
        .select(&["broyden".into()], &["nominal".into()])
        .unwrap();
    spec.targets = 2;
    spec.paths = 0;
    let runs = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap();
    let dir = common::tempdir("benchmark-figures");
    let files = write_outputs(&dir, &runs).unwrap();
    let names: Vec<_> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "runs.csv",
            "summary.json",
            "success_rate.png",
            "time_to_goal.png"
        ]
    );
    for map in &files[2..] {
        let (width, height, pixels) = common::read_png_rgb(map);
        assert!(
            width > 300 && height > 100,
            "{}: {width}x{height}",
            map.display()
        );
        // The one cell is filled with its value's colour, red through yellow to green.
        let coloured = pixels
            .iter()
            .filter(|&&p| common::hue_saturation(p).1 > 0.2)
            .count();
        assert!(
            coloured > 1000,
            "{}: {coloured} coloured pixels",
            map.display()
        );
    }
}
