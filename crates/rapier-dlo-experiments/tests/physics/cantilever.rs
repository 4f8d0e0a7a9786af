//! A clamped rod bends under its own weight as beam theory says.

use rapier_dlo_experiments::beam::{BeamSetting, LENGTH, elastica_tip_deflection};

/// Settles a cantilever of `links` links (in multibodies of at most `multibody_links`, each
/// factorised by `solver`) and the given rigidity, and returns (simulated, reference) tip drop.
fn cantilever(
    links: usize,
    multibody_links: usize,
    solver: &'static str,
    bending: f64,
    mass: f64,
    settle: f64,
) -> (f64, f64) {
    let setting = BeamSetting {
        links,
        multibody_links,
        solver,
        bending,
        mass,
        ..BeamSetting::stiff()
    };
    let simulated = setting.tip_drop(settle).unwrap();
    let w = mass * 9.81 / LENGTH;
    (simulated, elastica_tip_deflection(LENGTH, w, bending))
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
