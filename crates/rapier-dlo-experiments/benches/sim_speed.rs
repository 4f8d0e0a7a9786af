//! Simulation speed at equal accuracy, from 20 to 200 links.
//!
//! The free-motion scene (the first seconds of its 3D gripper path) at 20, 50, 100 and 200
//! links, for each engine at several time steps. Every run's error is the RMS distance of its
//! 10 features over every control period from that engine's own converged run, beside the
//! gripper weld's largest position gap and angle. It prints the cost at the README's settings,
//! the cheapest setting within 1 mm and 5 mm of the converged run, and the cost per physics
//! step against the link count, and writes them to `--json FILE` and a log-log PNG.
//!
//! It then times self-collision at 20, 50 and 100 links: `physics.self_collision` on and off,
//! interleaved in this process, in free motion (nothing touches) and in the coil scene (a rope
//! dropped onto itself on a table), and prints the ratio of their wall times
//! (`-- --self-collision` runs only that part).
//!
//! Last, the beam tests at several time steps (`-- --beam` runs only that part): the stiff
//! cantilever's static tip drop against the elastica, and the weightless one released from a
//! bend, its first frequency against Euler-Bernoulli and the amplitude it keeps per cycle
//! without physical damping (the integrator's numerical damping); for each, the cheapest
//! setting within 1% of the reference and its wall time per simulated second. With
//! `--pyelastica PYTHON` (a Python with `pyelastica`) the same two experiments run in
//! PyElastica's Cosserat rod (`benches/reference/pyelastica_beam.py`) in the same run.
//!
//! Then an extensible rod's cost (`-- --stretch` runs only that part): the free-motion scene at
//! 20, 50 and 100 links with the rod inextensible, `Section` (E A = 4 EI / r^2) and a stiff
//! cable's E A = 1e5 N, interleaved in this process; it prints each one's wall-time ratio to
//! the inextensible rod's, its features' RMS distance from the inextensible run, and the stiff
//! cantilever's static tip drop against the elastica with each stretch.
//!
//! `cargo bench --bench sim_speed` (about 10 minutes; `-- --quick` for 20 and 50 links in
//! about a minute). Options: `--out DIR` (default `out/sim_speed`), `--json FILE`, and
//! `--mujoco PYTHON` (a Python with `mujoco<4`) to run MuJoCo's cable
//! (`benches/reference/mujoco_cable.py`) beside it at 20 and 50 links.
//!
//! rapier-dlo runs one multibody with the articulated solver (the default, `Auto`, in this
//! workspace) and with the dense one (Rapier's own, `physics.multibody_solver: Dense`), and
//! the rope in pieces of 20
//! links (`physics.multibody_links: 20`). Its converged run is one dense multibody at dt
//! 1/600 s up to 100 links; at 200 links, where that run would take a quarter of an hour, it is
//! one articulated multibody at dt 1/600 s (the articulated run at dt 1/600 s is measured
//! against the dense one up to 100 links), and the dense solver is not run.

use rapier_dlo::Scene;
use rapier_dlo::scene::{Count, MultibodySolver, NonNegative, Positive};
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::beam::{self, BeamSetting};
use rapier_dlo_experiments::intervals::median;
use rapier_dlo_experiments::plot::{Mark, Panel, Series, colors, draw_grid};
use rapier_dlo_experiments::scripted::{feature_rms_distance, run_scripted, with_links};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One measured setting: a row of the JSON.
#[derive(Clone, Debug, Serialize)]
struct Row {
    engine: String,
    links: usize,
    /// rapier-dlo's `multibody_solver` (`Dense` or `Articulated`); empty for MuJoCo.
    solver: String,
    dt: f64,
    substeps: usize,
    /// Multibody pieces (rapier-dlo) or 1.
    pieces: usize,
    /// Constraint iterations per substep and piece (rapier-dlo; 0 for MuJoCo).
    iterations: usize,
    /// `reference`, `default` (the README's settings: one dense multibody, dt 1/60 s),
    /// `articulated` (one articulated multibody, dt 1/60 s), `pieces` (dense multibodies of 20
    /// links, dt 1/60 s) or `ladder` (other time steps).
    role: String,
    x_real_time: f64,
    us_per_step: f64,
    traj_rms_m: f64,
    weld_gap_m: f64,
    weld_angle_deg: f64,
    /// What ended the run early, if anything (its trajectory error is then not measured).
    blow_up: Option<String>,
}

struct Run {
    row: Row,
    features: Vec<Vec<f32>>,
}

/// The free-motion scene with `links` links (thinner when a link would be shorter than the
/// rope is thick), cut to `seconds` of motion.
fn scene(base: &Scene, links: usize, seconds: f32) -> Scene {
    let mut scene = with_links(base, links);
    scene.duration = NonNegative::new(seconds).expect("a duration");
    scene
}

/// How a rapier-dlo run is set up.
#[derive(Clone, Copy)]
struct Setting {
    steps_per_second: f32,
    solver: MultibodySolver,
    multibody_links: usize,
    iterations: usize,
}

fn rapier(scene: &Scene, setting: Setting, role: &str) -> Run {
    let Setting {
        steps_per_second,
        solver,
        multibody_links,
        iterations,
    } = setting;
    let dt = 1.0 / steps_per_second;
    let mut scene = scene.clone();
    scene.physics.dt = Positive::new(dt).expect("a step");
    scene.physics.multibody_solver = solver;
    scene.physics.multibody_links = Count::new(multibody_links).expect("links");
    scene.physics.joint_iterations = Count::new(iterations).expect("iterations");
    let mut features = Vec::new();
    let s = run_scripted(&scene, &RunOptions::default(), |w| {
        features.push(w.flat_features().to_vec())
    })
    .expect("the scene runs");
    let links = scene.dlo.links.get();
    let row = Row {
        engine: "rapier-dlo".into(),
        links,
        solver: format!("{solver:?}"),
        dt: dt as f64,
        substeps: scene.physics.substeps.get(),
        pieces: rapier_dlo::scene::multibody_pieces(links, multibody_links),
        iterations,
        role: role.into(),
        x_real_time: s.real_time_factor,
        us_per_step: s.wall_seconds * 1e6 / s.steps.max(1) as f64,
        traj_rms_m: f64::NAN,
        weld_gap_m: s.invariants.weld_gap_m as f64,
        weld_angle_deg: s.invariants.weld_angle_deg as f64,
        blow_up: s.blow_up,
    };
    Run { row, features }
}

fn mujoco(python: &str, links: usize, dt: f64, seconds: f32, role: &str) -> Option<Run> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/reference/mujoco_cable.py");
    let out = std::process::Command::new(python)
        .arg(&script)
        .args(["--dt", &dt.to_string(), "--seconds", &seconds.to_string()])
        .args(["--links", &links.to_string(), "--features"])
        .output()
        .ok()
        .filter(|o| o.status.success())?;
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    let features: Vec<Vec<f32>> = serde_json::from_value(v["features"].clone()).ok()?;
    let x_real_time = v["real_time_factor"].as_f64()?;
    let blown = v["nan"].as_bool().unwrap_or(true);
    Some(Run {
        row: Row {
            engine: format!("MuJoCo {}", v["mujoco"].as_str().unwrap_or("?")),
            links,
            solver: String::new(),
            dt,
            substeps: 1,
            pieces: 1,
            iterations: 0,
            role: role.into(),
            x_real_time,
            us_per_step: 1e6 * dt / x_real_time,
            traj_rms_m: f64::NAN,
            weld_gap_m: v["max_weld_gap_m"].as_f64()?,
            weld_angle_deg: v["max_weld_angle_deg"].as_f64()?,
            blow_up: blown.then(|| "non-finite state".to_string()),
        },
        features,
    })
}

/// Fills in each run's error against the reference (the first run) and returns the rows.
fn against_reference(runs: Vec<Run>) -> Vec<Row> {
    let Some(reference) = runs.first().map(|r| r.features.clone()) else {
        return Vec::new();
    };
    runs.into_iter()
        .map(|mut r| {
            if r.row.blow_up.is_none() {
                r.row.traj_rms_m =
                    feature_rms_distance(&r.features, &reference).unwrap_or(f64::NAN);
            }
            r.row
        })
        .collect()
}

fn print_row(r: &Row) {
    println!(
        "{:<14} {:<11} {:>5} {:>9} {:>6} {:>5} {:<11} {:>10.1} {:>10.0} {:>9.3} {:>9.3} {:>9.3}{}",
        r.engine,
        r.solver,
        r.links,
        format!("1/{:.0}", 1.0 / r.dt),
        r.pieces,
        r.iterations,
        r.role,
        r.x_real_time,
        r.us_per_step,
        1e3 * r.traj_rms_m,
        1e3 * r.weld_gap_m,
        r.weld_angle_deg,
        r.blow_up
            .as_deref()
            .map_or(String::new(), |b| format!("  (stopped: {b})"))
    );
}

/// The fastest non-reference row of `engine` at `links` within `tolerance` of its reference.
fn cheapest<'a>(rows: &'a [Row], engine: &str, links: usize, tolerance: f64) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| r.engine.starts_with(engine) && r.links == links && r.role != "reference")
        .filter(|r| r.traj_rms_m <= tolerance)
        .max_by(|a, b| a.x_real_time.total_cmp(&b.x_real_time))
}

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

/// Wall seconds with `physics.self_collision` on and off, `rounds` times each, interleaved, in
/// the free-motion scene (nothing touches: the cost of the extra pairs alone) and the coil
/// scene (a rope dropped onto itself), each rope thinned like [`scene`]'s where its links are
/// short; prints the medians and their ratio per link count.
fn self_collision_cost(link_counts: &[usize], rounds: usize) {
    let dir = Path::new("scenes");
    println!(
        "\nself-collision on and off, 10 s of each scene, {rounds} rounds interleaved\n\
         {:<12} {:>5} {:>9} {:>9} {:>9} {:>18}",
        "scene", "links", "on, s", "off, s", "on / off", "closest at end"
    );
    for name in ["free_motion", "coil"] {
        let base = Scene::load(dir.join(format!("{name}.ron"))).expect("shipped scene");
        for &links in link_counts {
            let scene = scene(&base, links, 10.0);
            let (mut on, mut off) = (Vec::new(), Vec::new());
            let (mut closest, mut stopped) = (f32::NAN, None);
            for _ in 0..rounds {
                for (enabled, times) in [(true, &mut on), (false, &mut off)] {
                    let mut scene = scene.clone();
                    scene.physics.self_collision = enabled;
                    // Measured once, at the end: the pairwise search is quadratic in the
                    // links and must not weigh on the timed steps.
                    let end =
                        scene.duration.get() as f64 - 0.5 / scene.control_rate_hz.get() as f64;
                    let mut last = f32::NAN;
                    let s = run_scripted(&scene, &RunOptions::default(), |w| {
                        if w.time() >= end {
                            last = w
                                .dlo()
                                .closest_self_approach(&w.physics.bodies)
                                .map_or(f32::NAN, |c| c.2)
                        }
                    })
                    .expect("the scene runs");
                    times.push(s.wall_seconds);
                    if enabled {
                        closest = last;
                    }
                    if s.blow_up.is_some() {
                        stopped = Some((enabled, s.sim_seconds));
                    }
                }
            }
            let (on, off) = (median(&mut on), median(&mut off));
            let ratio = match stopped {
                None => format!("{:.2}", on / off),
                Some((enabled, at)) => {
                    let which = if enabled { "on" } else { "off" };
                    format!("({which} stopped at {at:.1} s)")
                }
            };
            println!(
                "{name:<12} {links:>5} {on:>9.3} {off:>9.3} {ratio:>9} {:>9.1} mm of {:.0}",
                closest * 1e3,
                2e3 * scene.dlo.radius.get()
            );
        }
    }
}

/// The stretch settings [`stretch_cost`] compares, as scene text and as scene values.
const STRETCHES: [(&str, &str); 3] = [
    ("inextensible", "Inextensible"),
    ("section", "Section"),
    ("EA 1e5 N", "AxialRigidity(100000)"),
];

/// Wall seconds of the free-motion scene with each of [`STRETCHES`], `rounds` times each,
/// interleaved; prints the medians, their ratio to the inextensible rod and the features' RMS
/// distance from the inextensible run; then the stiff cantilever's tip drop with each.
fn stretch_cost(link_counts: &[usize], rounds: usize) {
    let dir = Path::new("scenes");
    let base = Scene::load(dir.join("free_motion.ron")).expect("shipped scene");
    println!(
        "
stretch: 10 s of free motion, {rounds} rounds interleaved
{:<14} {:>5} {:>9} {:>13} {:>16}",
        "rod", "links", "wall, s", "/ inextensible", "RMS from it, mm"
    );
    for &links in link_counts {
        let scene = scene(&base, links, 10.0);
        let mut times = vec![Vec::new(); STRETCHES.len()];
        let mut features = vec![Vec::new(); STRETCHES.len()];
        for _ in 0..rounds {
            for (k, (_, text)) in STRETCHES.iter().enumerate() {
                let mut scene = scene.clone();
                scene.dlo.stretch = ron::from_str(text).expect("a stretch");
                let mut run = Vec::new();
                let s = run_scripted(&scene, &RunOptions::default(), |w| {
                    run.push(w.flat_features().to_vec())
                })
                .expect("the scene runs");
                assert!(s.blow_up.is_none(), "{text}: {:?}", s.blow_up);
                times[k].push(s.wall_seconds);
                features[k] = run;
            }
        }
        let medians: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
        for (k, (name, _)) in STRETCHES.iter().enumerate() {
            let rms = feature_rms_distance(&features[k], &features[0]).expect("same periods");
            println!(
                "{name:<14} {links:>5} {:>9.3} {:>13.2} {:>16.3}",
                medians[k],
                medians[k] / medians[0],
                1e3 * rms
            );
        }
    }
    let reference = beam::elastica_tip_deflection(
        beam::LENGTH,
        beam::MASS * 9.81 / beam::LENGTH,
        beam::STIFF_BENDING,
    );
    println!(
        "
stiff cantilever, 20 links, dt 1/60: static tip drop against the elastica's {:.3} mm",
        1e3 * reference
    );
    for (name, text) in STRETCHES {
        let setting = BeamSetting {
            stretch: text,
            ..BeamSetting::stiff()
        };
        let drop = setting.tip_drop(20.0).expect("the cantilever settles");
        println!(
            "{name:<14} {:>9.3} mm ({:+.2}%)",
            1e3 * drop,
            100.0 * (drop / reference - 1.0)
        );
    }
}

/// One engine's result for one beam experiment at one time step: a row of the JSON's `beam`.
#[derive(Clone, Debug, Serialize)]
struct BeamRow {
    engine: String,
    /// `static` (the tip drop after settling) or `vibration` (the released rod).
    case: &'static str,
    /// Links (rapier-dlo) or elements (PyElastica).
    elements: usize,
    dt: f64,
    /// The tip drop (m) or the first frequency (Hz).
    value: f64,
    /// Its reference: the elastica's drop or Euler-Bernoulli's frequency.
    reference: f64,
    /// Amplitude kept per cycle without physical damping (vibration only).
    kept_per_cycle: Option<f64>,
    wall_per_simulated_second: f64,
    /// What ended the run, if anything.
    failed: Option<String>,
}

impl BeamRow {
    fn error(&self) -> f64 {
        (self.value - self.reference).abs() / self.reference
    }
}

/// A summary line of the beam bench: the case, what the cheapest row must meet, and the test.
type Criterion = (&'static str, &'static str, fn(&BeamRow) -> bool);

/// Seconds the cantilever settles and the released rod vibrates, in both engines.
const SETTLE_SECONDS: f64 = 3.0;
const VIBRATION_SECONDS: f64 = 4.0;

/// rapier-dlo's beam experiments (`BeamSetting::stiff`, one articulated multibody of 20
/// links, one substep) at step `dt`, with the joint springs integrated by `springs`
/// (`physics.spring_integration`).
fn rapier_beam(case: &'static str, dt: f64, springs: &'static str) -> BeamRow {
    let setting = BeamSetting {
        dt,
        springs,
        ..BeamSetting::stiff()
    };
    let started = std::time::Instant::now();
    let (seconds, result) = match case {
        "static" => (
            SETTLE_SECONDS,
            setting.tip_drop(SETTLE_SECONDS).map(|d| (d, None)),
        ),
        _ => (
            VIBRATION_SECONDS,
            setting.released_tip(0.0, VIBRATION_SECONDS).map(|tip| {
                match beam::period_and_decay(&tip) {
                    Some((period, kept)) => (1.0 / period, Some(kept)),
                    None => (f64::NAN, None),
                }
            }),
        ),
    };
    let wall = started.elapsed().as_secs_f64();
    let engine = match springs {
        "BackwardEuler" => "rapier-dlo".to_string(),
        other => format!("rapier-dlo {other}"),
    };
    beam_row(
        engine,
        case,
        setting.links,
        dt,
        wall / seconds,
        result.map_err(|e| e.to_string()),
    )
}

/// PyElastica's beam experiments with `elements` elements at step `dt` (`None` when the script
/// cannot run at all).
fn pyelastica_beam(python: &str, case: &'static str, elements: usize, dt: f64) -> Option<BeamRow> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/reference/pyelastica_beam.py");
    let (which, seconds) = match case {
        "static" => ("cantilever", SETTLE_SECONDS),
        _ => ("vibration", VIBRATION_SECONDS),
    };
    let out = std::process::Command::new(python)
        .arg(&script)
        .args(["--case", which, "--dt", &dt.to_string()])
        .args(["--seconds", &seconds.to_string()])
        .args(["--elements", &elements.to_string()])
        .output()
        .ok()
        .filter(|o| o.status.success())?;
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    let engine = format!("PyElastica {}", v["pyelastica"].as_str().unwrap_or("?"));
    let result = if v["nan"].as_bool().unwrap_or(true) {
        Err("non-finite state".to_string())
    } else if case == "static" {
        Ok((v["tip_drop_m"].as_f64()?, None))
    } else {
        let tip: Vec<(f64, f64)> = serde_json::from_value(v["tip"].clone()).ok()?;
        let mean = tip.iter().map(|(_, z)| z).sum::<f64>() / tip.len() as f64;
        let about_mean: Vec<(f64, f64)> = tip.iter().map(|&(t, z)| (t, z - mean)).collect();
        Ok(match beam::period_and_decay(&about_mean) {
            Some((period, kept)) => (1.0 / period, Some(kept)),
            None => (f64::NAN, None),
        })
    };
    Some(beam_row(
        engine,
        case,
        elements,
        dt,
        v["wall_per_simulated_second"].as_f64()?,
        result,
    ))
}

fn beam_row(
    engine: String,
    case: &'static str,
    elements: usize,
    dt: f64,
    wall_per_simulated_second: f64,
    result: Result<(f64, Option<f64>), String>,
) -> BeamRow {
    let reference = match case {
        "static" => beam::elastica_tip_deflection(
            beam::LENGTH,
            beam::MASS * 9.81 / beam::LENGTH,
            beam::STIFF_BENDING,
        ),
        _ => beam::euler_bernoulli_first_hz(beam::LENGTH, beam::MASS, beam::STIFF_BENDING),
    };
    let (value, kept_per_cycle, failed) = match result {
        Ok((value, kept)) => (value, kept, None),
        Err(e) => (f64::NAN, None, Some(e)),
    };
    BeamRow {
        engine,
        case,
        elements,
        dt,
        value,
        reference,
        kept_per_cycle,
        wall_per_simulated_second,
        failed,
    }
}

/// The beam experiments in rapier-dlo and, given a Python with it, PyElastica, at each engine's
/// ladder of time steps (PyElastica's explicit integrator is unstable above about 1.5e-5 s for
/// this rod); prints every row and each engine's cheapest setting within 1% of the reference.
fn beam_comparison(python: Option<&str>) -> Vec<BeamRow> {
    let mut rows = Vec::new();
    println!(
        "\nthe stiff cantilever (0.5 m, EI {} N m^2): static tip drop after \
         {SETTLE_SECONDS} s, first frequency and amplitude kept per cycle over {VIBRATION_SECONDS} s\n\
         {:<18} {:<10} {:>8} {:>10} {:>10} {:>10} {:>8} {:>8} {:>12}",
        beam::STIFF_BENDING,
        "engine",
        "case",
        "elements",
        "dt",
        "value",
        "reference",
        "error %",
        "kept",
        "wall s / s"
    );
    let print = |r: &BeamRow| {
        let unit = if r.case == "static" { 1e3 } else { 1.0 };
        println!(
            "{:<18} {:<10} {:>8} {:>10.2e} {:>10.4} {:>10.4} {:>8.2} {:>8} {:>12.4}{}",
            r.engine,
            r.case,
            r.elements,
            r.dt,
            r.value * unit,
            r.reference * unit,
            100.0 * r.error(),
            r.kept_per_cycle.map_or("-".into(), |k| format!("{k:.3}")),
            r.wall_per_simulated_second,
            r.failed
                .as_deref()
                .map_or(String::new(), |f| format!("  ({f})"))
        );
    };
    for case in ["static", "vibration"] {
        let steps: &[f64] = match case {
            "static" => &[1.0 / 30.0, 1.0 / 60.0, 1.0 / 120.0, 1.0 / 240.0],
            _ => &[
                1.0 / 60.0,
                1.0 / 240.0,
                1.0 / 1000.0,
                1.0 / 2000.0,
                1.0 / 4000.0,
            ],
        };
        // The second-order springs change the dynamics only: the settled drop is the same.
        let springs: &[&str] = match case {
            "static" => &["BackwardEuler"],
            _ => &["BackwardEuler", "SecondOrder"],
        };
        for &springs in springs {
            for &dt in steps {
                let row = rapier_beam(case, dt, springs);
                print(&row);
                rows.push(row);
            }
        }
        if let Some(python) = python {
            // Its clamp holds the first element rigid, which shortens the beam by about half
            // an element: the error falls with the elements, and the step with them (the
            // explicit integrator's limit is proportional to an element's length). Refined
            // until a run is within 1%: every finer one costs more.
            let ladder = [
                (20, 1e-5),
                (20, 5e-6),
                (40, 5e-6),
                (80, 2.5e-6),
                (160, 1.25e-6),
                (320, 6.25e-7),
            ];
            for (elements, dt) in ladder {
                match pyelastica_beam(python, case, elements, dt) {
                    Some(row) => {
                        print(&row);
                        let within = row.error() <= 0.01;
                        rows.push(row);
                        if within {
                            break;
                        }
                    }
                    None => {
                        println!("PyElastica did not run ({case}, {elements} elements, dt {dt})")
                    }
                }
            }
        }
    }
    println!("(static values in mm, vibration in Hz)");
    // A vibration within 1% of its frequency may still lose most of its amplitude to the
    // integrator: the second criterion asks for both.
    let criteria: [Criterion; 3] = [
        ("static", "within 1% of the reference", |r| {
            r.error() <= 0.01
        }),
        ("vibration", "within 1% of the reference", |r| {
            r.error() <= 0.01
        }),
        (
            "vibration",
            "within 1% and keeping 98% of its amplitude per cycle",
            |r| r.error() <= 0.01 && r.kept_per_cycle.is_some_and(|k| k >= 0.98),
        ),
    ];
    for (case, what, passes) in criteria {
        println!("\ncheapest {what}");
        let engines: Vec<String> =
            rows.iter()
                .filter(|r| r.case == case)
                .fold(Vec::new(), |mut seen, r| {
                    if !seen.contains(&r.engine) {
                        seen.push(r.engine.clone());
                    }
                    seen
                });
        // rapier-dlo's cheapest row of this case, the baseline of the ratios.
        let mut baseline = None;
        for engine in engines {
            let best = rows
                .iter()
                .filter(|r| r.engine == engine && r.case == case && passes(r))
                .min_by(|a, b| {
                    a.wall_per_simulated_second
                        .total_cmp(&b.wall_per_simulated_second)
                });
            match best {
                Some(r) => println!(
                    "  {case:<10} {engine:<22} {} elements, dt {:.2e}: {:.4} wall s per simulated s \
                     ({:.2}% off{})",
                    r.elements,
                    r.dt,
                    r.wall_per_simulated_second,
                    100.0 * r.error(),
                    r.kept_per_cycle
                        .map_or(String::new(), |k| format!(", keeps {k:.3} per cycle"))
                ),
                None => println!("  {case:<10} {engine:<22} none of the steps tried"),
            }
            if engine == "rapier-dlo" {
                baseline = best.map(|r| r.wall_per_simulated_second);
            }
            if let (Some(r), Some(base)) = (best, &baseline)
                && engine != "rapier-dlo"
            {
                let ratio = r.wall_per_simulated_second / base;
                println!(
                    "  {case:<10} {engine} / rapier-dlo at their cheapest: {ratio:.prec$}x the wall time",
                    prec = if ratio < 10.0 { 2 } else { 0 }
                );
            }
        }
    }
    rows
}

fn main() {
    rapier_dlo_experiments::run_from_repository_root().expect("the repository root exists");
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--self-collision") {
        self_collision_cost(&[20, 50, 100], 5);
        return;
    }
    if args.iter().any(|a| a == "--stretch") {
        stretch_cost(&[20, 50, 100], 5);
        return;
    }
    let pyelastica = arg(&args, "--pyelastica");
    if args.iter().any(|a| a == "--beam") {
        let rows = beam_comparison(pyelastica.as_deref());
        if let Some(json) = arg(&args, "--json") {
            let text = serde_json::to_string_pretty(&serde_json::json!({ "beam": rows }))
                .expect("rows serialise");
            std::fs::write(&json, text).expect("the JSON file is writable");
            println!("wrote {json}");
        }
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    let out = PathBuf::from(arg(&args, "--out").unwrap_or_else(|| "out/sim_speed".into()));
    let python = arg(&args, "--mujoco");
    let dir = Path::new("scenes");
    let base = Scene::load(dir.join("free_motion.ron")).expect("shipped scene");
    let iterations = base.physics.joint_iterations.get();
    let (link_counts, seconds): (&[usize], f32) = if quick {
        (&[20, 50], 4.0)
    } else {
        (&[20, 50, 100, 200], 10.0)
    };
    println!(
        "free_motion, {seconds} s of motion; error = feature RMS from each engine's converged run\n\
         {:<14} {:<11} {:>5} {:>9} {:>6} {:>5} {:<11} {:>10} {:>10} {:>9} {:>9} {:>9}",
        "engine",
        "solver",
        "links",
        "dt",
        "pieces",
        "iter",
        "role",
        "x realtime",
        "us/step",
        "traj mm",
        "gap mm",
        "angle deg"
    );
    let mut rows = Vec::new();
    for &links in link_counts {
        let scene = scene(&base, links, seconds);
        let one = |steps_per_second, solver| Setting {
            steps_per_second,
            solver,
            multibody_links: links,
            iterations,
        };
        let (dense, articulated) = (MultibodySolver::Dense, MultibodySolver::Articulated);
        let mut plan = vec![(
            one(600.0, if links <= 100 { dense } else { articulated }),
            "reference",
        )];
        if links <= 100 {
            plan.extend([
                (one(30.0, dense), "ladder"),
                (one(60.0, dense), "dense"),
                (one(120.0, dense), "ladder"),
            ]);
        }
        plan.extend([
            (one(30.0, articulated), "ladder"),
            (one(60.0, articulated), "articulated"),
            (one(120.0, articulated), "ladder"),
        ]);
        if links <= 100 {
            // How far the articulated solver's converged run is from the dense one's.
            plan.push((one(600.0, articulated), "ladder"));
        }
        if links > 20 {
            plan.push((
                Setting {
                    multibody_links: 20,
                    ..one(60.0, dense)
                },
                "pieces",
            ));
        }
        let runs = plan
            .into_iter()
            .map(|(setting, role)| rapier(&scene, setting, role))
            .collect();
        let measured = against_reference(runs);
        measured.iter().for_each(print_row);
        rows.extend(measured);
        if let Some(python) = python.as_deref().filter(|_| links <= 50) {
            let mut runs = Vec::new();
            for (dt, role) in [
                (2e-4, "reference"),
                (1.0 / 500.0, "default"),
                (1.0 / 1000.0, "ladder"),
                (1.0 / 2000.0, "ladder"),
            ] {
                match mujoco(python, links, dt, seconds, role) {
                    Some(run) => runs.push(run),
                    None => println!("MuJoCo did not run at {links} links, dt {dt}"),
                }
            }
            let measured = against_reference(runs);
            measured.iter().for_each(print_row);
            rows.extend(measured);
        }
    }
    println!("\nequal accuracy: the fastest setting within the error of its own converged run");
    for &links in link_counts {
        for engine in ["rapier-dlo", "MuJoCo"] {
            for tolerance in [1e-3, 5e-3] {
                if let Some(r) = cheapest(&rows, engine, links, tolerance) {
                    println!(
                        "  {engine:<10} {links:>4} links, within {:.0} mm: {:>7.1}x real time \
                         ({} dt 1/{:.0}, traj {:.3} mm)",
                        tolerance * 1e3,
                        r.x_real_time,
                        r.solver,
                        1.0 / r.dt,
                        1e3 * r.traj_rms_m
                    );
                } else if let Some(best) = rows
                    .iter()
                    .filter(|r| r.engine.starts_with(engine) && r.links == links)
                    .filter(|r| r.role != "reference" && r.traj_rms_m.is_finite())
                    .min_by(|a, b| a.traj_rms_m.total_cmp(&b.traj_rms_m))
                {
                    println!(
                        "  {engine:<10} {links:>4} links, within {:.0} mm: none of the settings \
                         tried (closest: {:.3} mm at dt 1/{:.0}, {:.1}x real time)",
                        tolerance * 1e3,
                        1e3 * best.traj_rms_m,
                        1.0 / best.dt,
                        best.x_real_time
                    );
                }
            }
        }
    }
    let series = |engine: &str, role: &str, label: &str, color| {
        let points = rows
            .iter()
            .filter(|r| r.engine.starts_with(engine))
            // A rope of 20 links is one piece.
            .filter(|r| r.role == role || (role == "pieces" && r.role == "dense" && r.links <= 20))
            .map(|r| (r.links as f64, r.us_per_step))
            .collect();
        Series::line(label, color, points).with_mark(Mark::Line)
    };
    let panel = Panel {
        title: "cost per physics step at each engine's default step".into(),
        x_label: "links".into(),
        y_label: "wall us per step".into(),
        series: vec![
            series(
                "rapier-dlo",
                "dense",
                "rapier-dlo, one dense multibody (dt 1/60)",
                colors::FIRST,
            ),
            series(
                "rapier-dlo",
                "articulated",
                "rapier-dlo, one articulated multibody (dt 1/60, the default)",
                colors::SECOND,
            ),
            series(
                "rapier-dlo",
                "pieces",
                "rapier-dlo, dense pieces of 20 links (dt 1/60)",
                colors::ORANGE,
            ),
            series(
                "MuJoCo",
                "default",
                "MuJoCo cable (dt 1/500)",
                colors::MEASURED,
            ),
        ],
        log_x: true,
        log_y: true,
        ..Panel::default()
    };
    self_collision_cost(&[20, 50, 100], if quick { 1 } else { 5 });
    stretch_cost(&[20, 50, 100], if quick { 1 } else { 5 });
    let beam_rows = beam_comparison(pyelastica.as_deref());
    let png = out.join("cost_per_step.png");
    match draw_grid(&png, "free motion", &[panel], 1, (760, 520)) {
        Ok(()) => println!("\nwrote {}", png.display()),
        Err(e) => println!("\nno figure: {e}"),
    }
    if let Some(json) = arg(&args, "--json") {
        let text =
            serde_json::to_string_pretty(&serde_json::json!({ "rows": rows, "beam": beam_rows }))
                .expect("rows serialise");
        std::fs::write(&json, text).expect("the JSON file is writable");
        println!("wrote {json}");
    }
}
