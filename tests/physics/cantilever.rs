//! A clamped rod bends under its own weight as beam theory says.

use crate::common;

use rapier_dlo::sim::DloWorld;

/// Tip deflection of a clamped, initially horizontal elastica of length `l` under a uniform
/// load `w` (N/m) with bending rigidity `ei`: solves `theta'' = -(w/EI)(L - s) cos(theta)`,
/// `theta(0) = 0`, `theta'(L) = 0` by shooting on `theta'(0)` with RK4, and integrates
/// `sin(theta)` for the vertical deflection.
fn elastica_tip_deflection(l: f64, w: f64, ei: f64) -> f64 {
    let shoot = |kappa0: f64| -> (f64, f64) {
        let n = 4000;
        let h = l / n as f64;
        let (mut theta, mut kappa, mut drop) = (0.0_f64, kappa0, 0.0_f64);
        let f = |s: f64, th: f64| -(w / ei) * (l - s) * th.cos();
        for i in 0..n {
            let s = i as f64 * h;
            let (k1t, k1k, k1d) = (kappa, f(s, theta), theta.sin());
            let (k2t, k2k, k2d) = (
                kappa + 0.5 * h * k1k,
                f(s + 0.5 * h, theta + 0.5 * h * k1t),
                (theta + 0.5 * h * k1t).sin(),
            );
            let (k3t, k3k, k3d) = (
                kappa + 0.5 * h * k2k,
                f(s + 0.5 * h, theta + 0.5 * h * k2t),
                (theta + 0.5 * h * k2t).sin(),
            );
            let (k4t, k4k, k4d) = (
                kappa + h * k3k,
                f(s + h, theta + h * k3t),
                (theta + h * k3t).sin(),
            );
            theta += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
            kappa += h / 6.0 * (k1k + 2.0 * k2k + 2.0 * k3k + k4k);
            drop += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        }
        (kappa, drop)
    };
    let (mut lo, mut hi) = (0.0, w * l * l / (2.0 * ei));
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if shoot(mid).0 > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    shoot(0.5 * (lo + hi)).1
}

/// Settles a cantilever of `links` links (in multibodies of at most `multibody_links`, each
/// factorised by `solver`) and the given rigidity, and returns (simulated, reference) tip drop.
fn cantilever(
    links: usize,
    multibody_links: usize,
    solver: &str,
    bending: f64,
    mass: f64,
    settle: f64,
) -> (f64, f64) {
    let length = 0.5;
    // A link must stay longer than the rope is thick.
    let radius = (0.4 * length / links as f64).min(0.005);
    let scene = common::inline_scene(&format!(
        "(
            physics: (dt: 0.016666668, multibody_links: {multibody_links},
                      multibody_solver: {solver}),
            dlo: (links: {links}, length: {length}, radius: {radius}, mass: Total({mass}),
                  stiffness: Rigidities(bending: {bending}, twisting: {bending}),
                  damping_time: 0.4, fixed_end: (0, 0, 1), direction: (1, 0, 0),
                  shape: Straight),
            gripper: None,
            control_rate_hz: 10,
            settle_seconds: {settle},
        )"
    ));
    let world = DloWorld::new(&scene).unwrap();
    let tip = world.features().last().copied().unwrap();
    let simulated = 1.0 - tip.z as f64;
    let w = mass * 9.81 / length;
    (simulated, elastica_tip_deflection(length, w, bending))
}

#[test]
fn elastica_reference_matches_linear_theory_for_small_loads() {
    let (l, w, ei) = (0.5_f64, 0.922, 0.29);
    let linear = w * l.powi(4) / (8.0 * ei);
    let large = elastica_tip_deflection(l, w, ei);
    assert!(
        (large - linear).abs() / linear < 0.01,
        "{large} vs {linear}"
    );
}

/// Tip drop within 1% of `reference` at 20, 50 and 100 links, in multibodies of at most
/// `multibody_links` links (`None`: one multibody), with the dense and the articulated
/// solver (one multibody) or the dense one (pieces).
fn assert_tip_drop(
    bending: f64,
    settle: f64,
    multibody_links: Option<usize>,
    name: &str,
    reference: f64,
) {
    let solvers: &[&str] = match multibody_links {
        None => &["Dense", "Articulated"],
        Some(_) => &["Dense"],
    };
    for (links, solver) in [20, 50, 100]
        .into_iter()
        .flat_map(|links| solvers.iter().map(move |&solver| (links, solver)))
    {
        let per_body = multibody_links.unwrap_or(links);
        let pieces = links.div_ceil(per_body);
        let (simulated, _) = cantilever(links, per_body, solver, bending, 0.047, settle);
        let err = (simulated - reference).abs() / reference;
        println!(
            "{links} links in {pieces} multibodies ({solver}): tip drop {simulated:.5} m, {name} \
             {reference:.5} m ({:.2}%)",
            100.0 * err
        );
        assert!(
            err < 0.01,
            "{links} links in {pieces} multibodies ({solver}): tip drop {simulated:.5} m vs {name} \
             {reference:.5} m ({:.2}%)",
            100.0 * err
        );
    }
}

#[test]
fn stiff_rod_matches_linear_beam_theory() {
    let bending = 0.29;
    let w = 0.047 * 9.81 / 0.5;
    assert_tip_drop(
        bending,
        3.0,
        None,
        "w L^4 / 8 EI",
        w * 0.5f64.powi(4) / (8.0 * bending),
    );
}

#[test]
fn soft_rod_matches_large_deflection_elastica() {
    let bending = 5e-3;
    let reference = elastica_tip_deflection(0.5, 0.047 * 9.81 / 0.5, bending);
    assert!(
        (reference - 0.424).abs() < 0.005,
        "reference elastica {reference}"
    );
    assert_tip_drop(bending, 4.0, None, "elastica", reference);
}

/// A soft rope cut into multibodies of 20 links bends as one multibody does. (A stiff rod in
/// pieces does not yet: the README's speed section says why.)
#[test]
fn soft_rod_in_pieces_matches_large_deflection_elastica() {
    let bending = 5e-3;
    let reference = elastica_tip_deflection(0.5, 0.047 * 9.81 / 0.5, bending);
    assert_tip_drop(bending, 4.0, Some(20), "elastica", reference);
}
