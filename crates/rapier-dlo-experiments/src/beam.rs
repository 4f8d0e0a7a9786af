//! The clamped rod against beam theory: the references (the static tip drop of a linear beam
//! and of the large-deflection elastica, the Euler-Bernoulli first bending frequency) and
//! rapier-dlo's two beam experiments (a cantilever settling under its weight, a weightless one
//! released from a bend), shared by the physics tests and the speed bench, which runs the same
//! experiments in PyElastica.

use rapier_dlo::Scene;
use rapier_dlo::scene::SceneError;
use rapier_dlo::sim::{DloWorld, SimError};

/// The test rod's length, m.
pub const LENGTH: f64 = 0.5;
/// The test rod's mass, kg (the free-motion rope's).
pub const MASS: f64 = 0.047;
/// The stiff test rod's bending rigidity, N m^2 (its tip drops 2.5 cm under its weight).
pub const STIFF_BENDING: f64 = 0.29;
/// Gravity, m/s^2.
const G: f64 = 9.81;

/// Tip deflection of a clamped, initially horizontal elastica of length `l` under a uniform
/// load `w` (N/m) with bending rigidity `ei`: solves `theta'' = -(w/EI)(L - s) cos(theta)`,
/// `theta(0) = 0`, `theta'(L) = 0` by shooting on `theta'(0)` with RK4, and integrates
/// `sin(theta)` for the vertical deflection.
///
/// ```
/// use rapier_dlo_experiments::beam::elastica_tip_deflection;
/// // A small load: the linear beam's w L^4 / 8 EI.
/// let (l, w, ei) = (0.5, 0.01, 0.29);
/// let linear = w * l * l * l * l / (8.0 * ei);
/// assert!((elastica_tip_deflection(l, w, ei) - linear).abs() < 1e-3 * linear);
/// ```
pub fn elastica_tip_deflection(l: f64, w: f64, ei: f64) -> f64 {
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

/// First bending frequency of a clamped-free Euler-Bernoulli beam of `length`, `mass` and
/// `bending` rigidity, Hz: `(1.8751^2 / 2 pi) sqrt(EI / (rho A L^4))`.
pub fn euler_bernoulli_first_hz(length: f64, mass: f64, bending: f64) -> f64 {
    let beta = 1.875_104_07_f64;
    beta * beta / (2.0 * std::f64::consts::PI) * (bending / (mass / length * length.powi(4))).sqrt()
}

/// Mean period from the upward zero crossings (linearly interpolated) of a signal about zero,
/// and the ratio of successive negative peaks (the amplitude kept per cycle); `None` with
/// fewer than three crossings.
pub fn period_and_decay(signal: &[(f64, f64)]) -> Option<(f64, f64)> {
    let crossings: Vec<f64> = signal
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * -w[0].1 / (w[1].1 - w[0].1))
        .collect();
    if crossings.len() < 3 {
        return None;
    }
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let troughs: Vec<f64> = crossings
        .windows(2)
        .map(|pair| {
            // The deepest point in the period before each upward crossing.
            signal
                .iter()
                .filter(|(t, _)| *t > pair[0] - period && *t < pair[0])
                .fold(0.0f64, |a, (_, z)| a.min(*z))
        })
        .collect();
    let decay = (troughs[troughs.len() - 1] / troughs[0]).powf(1.0 / (troughs.len() - 1) as f64);
    Some((period, decay))
}

/// A clamped rod of [`LENGTH`] in `links` links: how it is stepped and what it is made of.
#[derive(Clone, Copy, Debug)]
pub struct BeamSetting {
    /// Links of the rod (thinner than 5 mm where a link would be shorter than it is thick).
    pub links: usize,
    /// Links per multibody (`links` for one).
    pub multibody_links: usize,
    /// `physics.multibody_solver` by name: `Dense`, `Articulated` or `Auto`.
    pub solver: &'static str,
    /// Bending (and twisting) rigidity, N m^2.
    pub bending: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Physics step, s.
    pub dt: f64,
    /// Solver substeps.
    pub substeps: usize,
    /// `dlo.stretch` as written in a scene: `Inextensible`, `Section`, `AxialRigidity(EA)`.
    pub stretch: &'static str,
    /// `physics.spring_integration` by name: `BackwardEuler` or `Trapezoidal`.
    pub springs: &'static str,
}

impl BeamSetting {
    /// The stiff test rod of 20 links in one multibody, at dt 1/60 s with one substep.
    pub fn stiff() -> BeamSetting {
        BeamSetting {
            links: 20,
            multibody_links: 20,
            solver: "Auto",
            bending: STIFF_BENDING,
            mass: MASS,
            dt: 1.0 / 60.0,
            substeps: 1,
            stretch: "Inextensible",
            springs: "BackwardEuler",
        }
    }

    fn scene(&self, gravity: f64, body: &str, rest: &str) -> Result<Scene, SceneError> {
        let BeamSetting {
            links,
            multibody_links,
            solver,
            bending,
            mass,
            dt,
            substeps,
            stretch,
            springs,
        } = *self;
        // A link must stay longer than the rope is thick.
        let radius = (0.4 * LENGTH / links as f64).min(0.005);
        Scene::from_ron_str(
            "beam.ron",
            &format!(
                "(
                    physics: (dt: {dt}, substeps: {substeps}, multibody_links: {multibody_links},
                              multibody_solver: {solver}, spring_integration: {springs},
                              gravity: (0, 0, {})),
                    dlo: (links: {links}, length: {LENGTH}, radius: {radius}, mass: Total({mass}),
                          stiffness: Rigidities(bending: {bending}, twisting: {bending}),
                          stretch: {stretch}, fixed_end: (0, 0, 1), direction: (1, 0, 0), {body}),
                    gripper: None,
                    {rest}
                )",
                -gravity
            ),
        )
    }

    /// The tip's drop, m, after a horizontal cantilever settles under gravity for `settle`
    /// seconds with a physical damping time of 0.4 s (read every 0.1 s).
    ///
    /// # Errors
    /// A [`SimError`] when the scene is refused or the run blows up.
    pub fn tip_drop(&self, settle: f64) -> Result<f64, SimError> {
        let scene = self
            .scene(
                G,
                "damping_time: 0.4, shape: Straight",
                &format!("control_rate_hz: 10, settle_seconds: {settle},"),
            )
            .map_err(Box::new)?;
        let world = DloWorld::new(&scene)?;
        let tip = world.features().last().copied().expect("features");
        Ok(1.0 - tip.z as f64)
    }

    /// A weightless cantilever released from a uniform bend of 10° (an arc bulging down), with
    /// a physical damping time of `damping_time` s (0: none): its tip's height about its mean
    /// every control step (1 ms, or `dt` when longer) for `seconds`.
    ///
    /// # Errors
    /// A [`SimError`] when the scene is refused or the run blows up.
    pub fn released_tip(
        &self,
        damping_time: f64,
        seconds: f64,
    ) -> Result<Vec<(f64, f64)>, SimError> {
        let rate = (1.0 / self.dt).round().min(1000.0);
        let scene = self
            .scene(
                0.0,
                &format!(
                    "damping_time: {damping_time}, shape: Arc(bend_deg: 10.0, bulge: (0, 0, -1))"
                ),
                &format!("control_rate_hz: {rate}, settle_seconds: 0,"),
            )
            .map_err(Box::new)?;
        let mut world = DloWorld::new(&scene)?;
        let mut tip = Vec::new();
        while world.time() < seconds {
            tip.push((
                world.time(),
                world.features().last().expect("features").z as f64,
            ));
            world.step_command(&[])?; // no gripper: nothing to command
        }
        // About the mean: the straight rod the springs rest at leaves the clamp at the arc's
        // angle.
        let mean = tip.iter().map(|(_, z)| z).sum::<f64>() / tip.len() as f64;
        Ok(tip.iter().map(|&(t, z)| (t, z - mean)).collect())
    }
}
