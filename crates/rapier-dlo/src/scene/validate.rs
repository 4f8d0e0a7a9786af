//! Checks between fields, run on every scene whether it was read from a file or built in code.

use super::{
    DloSpec, FarEnd, HeldEnd, InitialShape, Motion, NearEnd, Scene, SceneError, TaskKind, Vec3,
};
use super::{dot, norm, normalize};
use crate::common::gripper_kinds;

/// The relative slack of the radius-against-link check: a few `f32` roundings of
/// `length / links`, so that a radius equal to the link in decimal is accepted.
const LINK_ROUNDING: f32 = 1e-6;

/// The error of a check failed by a scene or rod built in code (no file, no position).
fn in_memory((field, message): (String, String)) -> SceneError {
    SceneError::Invalid {
        file: "<in memory>".into(),
        line: 0,
        column: 0,
        field,
        message,
    }
}

impl Scene {
    /// Checks everything that relates several fields (a radius no longer than a link, a control
    /// period that is a whole number of physics steps, task features that exist, ...). Files
    /// are checked on load; a scene built or changed in code is checked by every entry point
    /// that runs it, and can be checked here first.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the dotted field path, e.g. `dlo.radius`; for a scene
    /// built in code the file is `<in memory>` and the position 0:0.
    ///
    /// ```
    /// use rapier_dlo::scene::{Positive, Scene};
    /// let mut scene = Scene::default();
    /// scene.dlo.radius = Positive::new(0.05).unwrap(); // a 5 cm radius in 25 mm links
    /// let err = scene.validate().unwrap_err();
    /// assert_eq!(err.field(), Some("dlo.radius"));
    /// ```
    pub fn validate(&self) -> Result<(), SceneError> {
        self.check().map_err(in_memory)
    }

    /// The checks of [`Scene::validate`]; returns the dotted field path and the reason.
    pub(super) fn check(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
        self.check_finite()?;
        self.check_bounds()?;
        self.dlo.check(self.gripper.is_some())?;
        for (i, other) in self.other_rods.iter().enumerate() {
            // The rod's checks name `dlo.*` fields: name this rod's instead.
            let prefix = format!("other_rods[{i}].rod");
            other
                .rod
                .check(other.far_end == FarEnd::Clamped)
                .map_err(|(field, message)| (field.replacen("dlo", &prefix, 1), message))?;
            check_other_rod_ends(i, other)?;
        }
        if self.near_gripper.is_some() && !self.dlo.near_end.is_clamped() {
            let held = match self.dlo.near_end {
                NearEnd::Pinned => "pinned",
                _ => "free",
            };
            return bad(
                "dlo.near_end",
                format!("a near_gripper holds the near end: it cannot also be {held}"),
            );
        }
        let slides =
            |g: &Option<super::GripperSpec>| g.as_ref().is_some_and(|g| g.slides_along.is_some());
        for (i, load) in self.loads.iter().enumerate() {
            let held = match load.at {
                HeldEnd::Near if slides(&self.near_gripper) => None,
                HeldEnd::Near if self.near_gripper.is_some() => Some("held by near_gripper"),
                HeldEnd::Near if self.dlo.near_end != NearEnd::Free => {
                    Some("held in place by dlo.near_end")
                }
                HeldEnd::Far if slides(&self.gripper) => None,
                HeldEnd::Far if self.gripper.is_some() => Some("held by gripper"),
                _ => None,
            };
            if let Some(held) = held {
                return Err(load_on_nothing(format!("loads[{i}].at"), load.at, held));
            }
        }
        let pieces =
            super::multibody_pieces(self.dlo.links.get(), self.physics.multibody_links.get());
        if self.physics.spring_integration == super::SpringIntegration::SecondOrder && pieces > 1 {
            return bad(
                "physics.spring_integration",
                format!(
                    "`SecondOrder` needs the rope in one multibody, but physics.multibody_links \
                     cuts its {} links into {pieces} pieces (the joints between pieces are \
                     backward-Euler motors)",
                    self.dlo.links.get()
                ),
            );
        }
        if let Err(e) =
            crate::common::steps_per_control(self.physics.dt.get(), self.control_rate_hz.get())
        {
            return bad("control_rate_hz", e.to_string());
        }
        for (name, g) in [
            ("gripper", &self.gripper),
            ("near_gripper", &self.near_gripper),
        ] {
            let Some(g) = g else { continue };
            if let Some(ws) = &g.workspace
                && (0..3).any(|i| ws.min[i] > ws.max[i])
            {
                return bad(
                    &format!("{name}.workspace"),
                    "min must be below max on every axis".into(),
                );
            }
            if let Some(guard) = &g.taut_guard
                && guard.straightness_margin.get() >= 1.0
            {
                return bad(
                    &format!("{name}.taut_guard.straightness_margin"),
                    "must be below 1 (a fraction of the rope's length)".into(),
                );
            }
            if let Some(rail) = g.slides_along {
                check_direction(&format!("{name}.slides_along"), rail)?;
            }
            let locks_rotation = g.locked_axes.rx || g.locked_axes.ry || g.locked_axes.rz;
            if g.kind == super::GripperKind::Translating
                && (locks_rotation || g.angular_speed_limit.is_some())
            {
                return bad(
                    &format!("{name}.kind"),
                    "rotation locks and `angular_speed_limit` need a `SixDof` gripper".into(),
                );
            }
        }
        if let Some(ws) = &self.collect.near_workspace
            && (0..3).any(|i| ws.min[i] > ws.max[i])
        {
            return bad(
                "collect.near_workspace",
                "min must be below max on every axis".into(),
            );
        }
        if self.features.smoothing.get() > 1.0 {
            return bad("features.smoothing", "must be in (0, 1]".into());
        }
        if self.features.count.get() < 2 && self.features.include_ends {
            return bad(
                "features.count",
                "with include_ends at least 2 features are needed (one per end)".into(),
            );
        }
        if let Some(task) = &self.task {
            let m = self.features.count.get();
            let features: Vec<crate::common::Feature> = match &task.kind {
                TaskKind::FixedTarget { feature, .. } | TaskKind::Path { feature, .. } => {
                    vec![*feature]
                }
                TaskKind::Sequence { targets, .. } | TaskKind::Shape { targets } => {
                    targets.iter().map(|t| t.0).collect()
                }
            };
            if features.is_empty() {
                return bad(
                    "task.kind",
                    "a Sequence or Shape needs at least one target".into(),
                );
            }
            if let TaskKind::Shape { .. } = &task.kind
                && let Some((k, f)) = features
                    .iter()
                    .enumerate()
                    .find(|(k, f)| features[..*k].contains(f))
            {
                return bad(
                    "task.kind",
                    format!("a Shape lists {f} twice (target {})", k + 1),
                );
            }
            if let Some(f) = features.iter().find(|f| f.number() > m) {
                return bad(
                    "task.kind",
                    format!("{f} does not exist: features are numbered 1..={m}"),
                );
            }
            if let TaskKind::Path { waypoints, .. } = &task.kind
                && (waypoints.is_empty() || waypoints.windows(2).any(|w| w[1].0 <= w[0].0))
            {
                return bad("task.kind", "path waypoint times must be increasing".into());
            }
            if self.gripper.is_none() && self.near_gripper.is_none() {
                return bad("task", "a task needs a controlled gripper".into());
            }
            for (k, peg) in task.route.iter().enumerate() {
                if !matches!(
                    self.obstacles.get(peg.obstacle),
                    Some(super::Obstacle::Cylinder { .. })
                ) {
                    return bad(
                        &format!("task.route[{k}].obstacle"),
                        format!(
                            "obstacle {} is not a Cylinder of the scene's {} obstacles",
                            peg.obstacle,
                            self.obstacles.len()
                        ),
                    );
                }
            }
        }
        let ws = &self.collect.workspace;
        if (0..3).any(|i| ws.min[i] > ws.max[i]) {
            return bad(
                "collect.workspace",
                "min must not exceed max on any axis".into(),
            );
        }
        if let Some(motion) = &self.motion {
            check_motion("motion", motion)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_obstacle(i, o)?;
        }
        Ok(())
    }
}

impl Scene {
    /// The scene's rods with the dotted prefix of their fields: `dlo`, then each of
    /// `other_rods` (`other_rods[i].rod`).
    fn rods(&self) -> impl Iterator<Item = (String, &DloSpec)> {
        std::iter::once(("dlo".to_string(), &self.dlo)).chain(
            self.other_rods
                .iter()
                .enumerate()
                .map(|(i, other)| (format!("other_rods[{i}].rod"), &other.rod)),
        )
    }
}

/// A rod's unchecked numbers (its end, direction and shape), named under `prefix`.
fn rod_vectors(prefix: &str, rod: &DloSpec) -> Vec<(String, Vec<f32>)> {
    let mut named = vec![
        (format!("{prefix}.fixed_end"), rod.fixed_end.to_vec()),
        (format!("{prefix}.direction"), rod.direction.to_vec()),
    ];
    let shape = format!("{prefix}.shape");
    match &rod.shape {
        InitialShape::Arc { bulge, .. } => named.push((shape, bulge.to_vec())),
        InitialShape::Helix { towards, .. } => named.push((shape, towards.to_vec())),
        InitialShape::Polyline(points) => named.push((shape, points.concat())),
        InitialShape::Straight => {}
    }
    named
}

/// List items are named by index, as the parse errors name them.
fn items(prefix: &str, values: Vec<Vec<f32>>) -> Vec<(String, Vec<f32>)> {
    values
        .into_iter()
        .enumerate()
        .map(|(k, v)| (format!("{prefix}[{k}]"), v))
        .collect()
}

/// The numbers of a script, item by item, for the finiteness and coordinate checks.
fn motion_values(field: &str, motion: Option<&Motion>) -> Vec<(String, Vec<f32>)> {
    match motion {
        Some(Motion::Waypoints(w)) => items(
            field,
            w.iter().map(|(t, p)| vec![*t, p[0], p[1], p[2]]).collect(),
        ),
        Some(Motion::Velocities(v)) => items(field, v.iter().map(|(_, u)| u.to_vec()).collect()),
        None => Vec::new(),
    }
}

/// The refusal of a load at `field` on an `end` that is `held` (how), where it would act on
/// nothing: the DLO's `loads` and each other rod's.
fn load_on_nothing(field: String, end: HeldEnd, held: &str) -> (String, String) {
    let why = format!("the {end:?} end is {held}: a load there would act on nothing");
    (field, why)
}

/// A direction must have a length.
fn check_direction(field: &str, direction: Vec3) -> Result<(), (String, String)> {
    if norm(direction) <= f32::EPSILON {
        return Err((field.into(), "must be a direction, not zero".into()));
    }
    Ok(())
}

/// An other rod's drive and loads: a drive moves a clamped far end, from where it starts,
/// within what its rail allows; a load acts on a free end or along a driven end's rail.
fn check_other_rod_ends(i: usize, other: &super::OtherRod) -> Result<(), (String, String)> {
    let at = |f: &str| format!("other_rods[{i}].{f}");
    let rail = match &other.drive {
        None => None,
        Some(_) if other.far_end != FarEnd::Clamped => {
            return Err((
                at("drive"),
                format!(
                    "drives a clamped far end, but far_end is {:?}",
                    other.far_end
                ),
            ));
        }
        Some(drive) => {
            let keyframes = &drive.keyframes;
            let field = at("drive.keyframes");
            match keyframes.first() {
                None => return Err((field, "needs at least one keyframe".into())),
                Some((t, d, r)) if *t != 0.0 || norm(*d) != 0.0 || norm(*r) != 0.0 => {
                    return Err((
                        field,
                        "the first keyframe is the start: time 0, no displacement or rotation"
                            .into(),
                    ));
                }
                Some(_) => {}
            }
            if keyframes.windows(2).any(|k| k[1].0 <= k[0].0) {
                return Err((field, "keyframe times must increase".into()));
            }
            if let Some(rail) = drive.slides_along {
                check_direction(&at("drive.slides_along"), rail)?;
                let rail = normalize(rail);
                // Off the rail by more than rounding: the end would be driven along it, or
                // the rail turned.
                let off = |v: Vec3, along: bool| {
                    let a = dot(v, rail);
                    let across = norm([v[0] - a * rail[0], v[1] - a * rail[1], v[2] - a * rail[2]]);
                    let stray = if along { a.abs() } else { across };
                    stray > 1e-6 * norm(v).max(1.0)
                };
                if let Some(k) = keyframes
                    .iter()
                    .position(|(_, d, r)| off(*d, true) || off(*r, false))
                {
                    return Err((
                        format!("{field}[{k}]"),
                        "a sliding end moves only across slides_along and turns only about it"
                            .into(),
                    ));
                }
            }
            drive.slides_along
        }
    };
    for (k, load) in other.loads.iter().enumerate() {
        let held = match load.at {
            HeldEnd::Near if other.rod.near_end != NearEnd::Free => {
                Some("held in place by rod.near_end")
            }
            HeldEnd::Far if other.far_end == FarEnd::Clamped && rail.is_none() => {
                Some("clamped, and not on a rail (drive.slides_along)")
            }
            HeldEnd::Far if other.far_end == FarEnd::Pinned => Some("pinned"),
            _ => None,
        };
        if let Some(held) = held {
            return Err(load_on_nothing(
                at(&format!("loads[{k}].at")),
                load.at,
                held,
            ));
        }
    }
    Ok(())
}

/// A waypoint script needs waypoints, at times from 0 on, increasing.
fn check_motion(field: &str, motion: &Motion) -> Result<(), (String, String)> {
    if let Motion::Waypoints(w) = motion {
        if w.is_empty() {
            return Err((field.into(), "Waypoints needs at least one waypoint".into()));
        }
        if w[0].0 < 0.0 || w.windows(2).any(|p| p[1].0 <= p[0].0) {
            return Err((
                field.into(),
                "waypoint times must be >= 0 and increasing".into(),
            ));
        }
    }
    Ok(())
}

/// An obstacle's rotation has an axis, its motion is a valid script and a heightfield is a
/// full grid of bounded size (finiteness and sizes are checked with every other number).
fn check_obstacle(i: usize, o: &super::Obstacle) -> Result<(), (String, String)> {
    let at = |f: &str| format!("obstacles[{i}].{f}");
    let rotation = o.rotation();
    if !rotation.is_identity() && norm(rotation.axis) < 1e-6 {
        return Err((at("rotation"), "the rotation axis must not be zero".into()));
    }
    if let Some(motion) = o.motion() {
        check_motion(&at("motion"), motion)?;
    }
    if let super::Obstacle::Heightfield { heights, .. } = o {
        let columns = heights.first().map_or(0, Vec::len);
        if heights.len() < 2 || columns < 2 {
            return Err((
                at("heights"),
                format!(
                    "a heightfield needs at least 2 rows of 2 heights, got {} rows",
                    heights.len()
                ),
            ));
        }
        if let Some(row) = heights.iter().position(|r| r.len() != columns) {
            return Err((
                at("heights"),
                format!(
                    "row {row} has {} heights where row 0 has {columns}",
                    heights[row].len()
                ),
            ));
        }
        let cells = heights.len() * columns;
        if cells > bounds::MAX_HEIGHTFIELD_CELLS {
            return Err((
                at("heights"),
                format!(
                    "{cells} heights exceed the limit of {}",
                    bounds::MAX_HEIGHTFIELD_CELLS
                ),
            ));
        }
    }
    Ok(())
}

/// The largest scene the library accepts: beyond these a run would exhaust memory or never
/// end, so they are refused before anything is built.
pub mod bounds {
    /// Links of the rod (and of each of `other_rods`).
    pub const MAX_LINKS: usize = 1_000;
    /// Rods beside the DLO (`other_rods`): each takes one of Rapier's 32 collision groups.
    pub const MAX_OTHER_RODS: usize = 15;
    /// Feature points.
    pub const MAX_FEATURES: usize = 1_000;
    /// Physics steps per control period.
    pub const MAX_STEPS_PER_CONTROL: f32 = 10_000.0;
    /// Seconds of settling, of a scripted run, of a task.
    pub const MAX_SECONDS: f32 = 86_400.0;
    /// Solver substeps per physics step.
    pub const MAX_SUBSTEPS: usize = 100;
    /// Constraint iterations per substep and rope piece, and in all (times the pieces).
    pub const MAX_JOINT_ITERATIONS: usize = 1_000;
    /// Simulated minutes of data collection (also for a task's model), one day.
    pub const MAX_MINUTES: f32 = 1_440.0;
    /// Numbers a collected data set may hold in memory (4 GB of `f32`).
    pub const MAX_DATASET_VALUES: f64 = 1e9;
    /// Hidden neurons of the network.
    pub const MAX_NEURONS: usize = 100_000;
    /// Training epochs.
    pub const MAX_EPOCHS: usize = 100_000;
    /// Mini-batch size.
    pub const MAX_BATCH: usize = 1_000_000;
    /// Shapes drawn for k-means.
    pub const MAX_KMEANS_SAMPLES: usize = 10_000_000;
    /// k-means restarts, and Lloyd iterations per restart.
    pub const MAX_KMEANS_ROUNDS: usize = 10_000;
    /// Largest magnitude of any coordinate, time or gravity component written in a scene.
    pub const MAX_COORDINATE: f32 = 1e5;
    /// Largest size (rope length and radius, obstacle dimensions), m: beyond it the contact
    /// queries lose all precision against a millimetre-thin rope.
    pub const MAX_SIZE: f32 = 1e3;
    /// Smallest size (rope radius, obstacle dimensions), m.
    pub const MIN_SIZE: f32 = 1e-6;
    /// Triangles of an obstacle mesh.
    pub const MAX_MESH_TRIANGLES: usize = 1_000_000;
    /// Cells of an obstacle heightfield.
    pub const MAX_HEIGHTFIELD_CELLS: usize = 1_000_000;
    /// Points of a polyline initial shape.
    pub const MAX_POLYLINE_POINTS: usize = 100_000;
}

impl Scene {
    /// Every number that has no checked type must at least be finite (NaN would otherwise be
    /// ignored by comparisons and the run would end "ok").
    fn check_finite(&self) -> Result<(), (String, String)> {
        let vectors = |v: &[f32]| v.iter().all(|x| x.is_finite());
        let mut named: Vec<(String, Vec<f32>)> = vec![
            ("physics.gravity".into(), self.physics.gravity.to_vec()),
            (
                "collect.workspace".into(),
                [self.collect.workspace.min, self.collect.workspace.max].concat(),
            ),
        ];
        for (prefix, rod) in self.rods() {
            named.extend(rod_vectors(&prefix, rod));
        }
        if let Some(ws) = self.gripper.as_ref().and_then(|g| g.workspace) {
            named.push(("gripper.workspace".into(), [ws.min, ws.max].concat()));
        }
        for (name, g) in [
            ("gripper", &self.gripper),
            ("near_gripper", &self.near_gripper),
        ] {
            if let Some(rail) = g.as_ref().and_then(|g| g.slides_along) {
                named.push((format!("{name}.slides_along"), rail.to_vec()));
            }
        }
        for (i, other) in self.other_rods.iter().enumerate() {
            let at = |f: &str| format!("other_rods[{i}].{f}");
            if let Some(drive) = &other.drive {
                named.extend(items(
                    &at("drive.keyframes"),
                    drive
                        .keyframes
                        .iter()
                        .map(|(t, d, r)| [&[*t][..], d, r].concat())
                        .collect(),
                ));
                if let Some(rail) = drive.slides_along {
                    named.push((at("drive.slides_along"), rail.to_vec()));
                }
            }
            for (k, load) in other.loads.iter().enumerate() {
                named.push((at(&format!("loads[{k}].force")), load.force.to_vec()));
            }
        }
        for (i, load) in self.loads.iter().enumerate() {
            named.push((format!("loads[{i}].force"), load.force.to_vec()));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            use super::Obstacle as O;
            let at = |f: &str| format!("obstacles[{i}].{f}");
            match o {
                O::Table { center, top, .. } => {
                    named.push((at("center"), center.to_vec()));
                    named.push((at("top"), vec![*top]));
                }
                O::Cylinder { center, base, .. } => {
                    named.push((at("center"), center.to_vec()));
                    named.push((at("base"), vec![*base]));
                }
                O::Ball { center, .. } | O::Cuboid { center, .. } => {
                    named.push((at("center"), center.to_vec()))
                }
                O::Capsule { a, b, .. } => {
                    named.push((at("a"), a.to_vec()));
                    named.push((at("b"), b.to_vec()));
                }
                O::Mesh { position, .. } => named.push((at("position"), position.to_vec())),
                O::Heightfield {
                    center, heights, ..
                } => {
                    named.push((at("center"), center.to_vec()));
                    named.push((at("heights"), heights.concat()));
                }
            }
            let rotation = o.rotation();
            named.push((
                at("rotation"),
                [&rotation.axis[..], &[rotation.degrees]].concat(),
            ));
            named.extend(motion_values(&at("motion"), o.motion()));
        }
        named.extend(motion_values("motion", self.motion.as_ref()));
        if let Some(task) = &self.task {
            match &task.kind {
                TaskKind::FixedTarget { position, .. } => {
                    named.push(("task.kind.position".into(), position.to_vec()))
                }
                TaskKind::Path { waypoints, .. } => named.extend(items(
                    "task.kind.waypoints",
                    waypoints
                        .iter()
                        .map(|(t, p)| vec![*t, p[0], p[1], p[2]])
                        .collect(),
                )),
                TaskKind::Sequence { targets, .. } | TaskKind::Shape { targets } => {
                    named.extend(items(
                        "task.kind.targets",
                        targets.iter().map(|(_, p)| p.to_vec()).collect(),
                    ))
                }
            }
            named.push(("task.snapshots".into(), task.snapshots.clone()));
        }
        if let Some((field, _)) = named.iter().find(|(_, v)| !vectors(v)) {
            return Err((field.clone(), "every value must be a finite number".into()));
        }
        let max = bounds::MAX_COORDINATE;
        if let Some((field, v)) = named
            .iter()
            .find(|(f, v)| !f.ends_with(".direction") && v.iter().any(|x| x.abs() > max))
        {
            let worst = v.iter().fold(0.0f32, |a, x| a.max(x.abs()));
            return Err((
                field.clone(),
                format!("{worst} exceeds the limit of {max} on any coordinate or time"),
            ));
        }
        self.check_sizes()
    }

    /// Lengths and radii within [`bounds::MIN_SIZE`] and [`bounds::MAX_SIZE`].
    fn check_sizes(&self) -> Result<(), (String, String)> {
        use super::Obstacle as O;
        let mut sizes: Vec<(String, f32)> = Vec::new();
        for (prefix, rod) in self.rods() {
            sizes.push((format!("{prefix}.length"), rod.length.get()));
            sizes.push((format!("{prefix}.radius"), rod.radius.get()));
            if let InitialShape::Helix { radius, pitch, .. } = rod.shape {
                sizes.push((format!("{prefix}.shape"), radius.get()));
                sizes.push((format!("{prefix}.shape"), pitch.get()));
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let at = |f: &str| format!("obstacles[{i}].{f}");
            match o {
                O::Table {
                    size, thickness, ..
                } => {
                    sizes.extend(size.iter().map(|v| (at("size"), v.get())));
                    sizes.push((at("thickness"), thickness.get()));
                }
                O::Cylinder { radius, height, .. } => {
                    sizes.push((at("radius"), radius.get()));
                    sizes.push((at("height"), height.get()));
                }
                O::Ball { radius, .. } | O::Capsule { radius, .. } => {
                    sizes.push((at("radius"), radius.get()))
                }
                O::Cuboid { half_extents, .. } => {
                    sizes.extend(half_extents.iter().map(|v| (at("half_extents"), v.get())))
                }
                O::Heightfield { size, .. } => {
                    sizes.extend(size.iter().map(|v| (at("size"), v.get())))
                }
                // A mesh's extent is checked when its file is read.
                O::Mesh { .. } => {}
            }
        }
        let (min, max) = (bounds::MIN_SIZE, bounds::MAX_SIZE);
        match sizes.into_iter().find(|(_, v)| !(min..=max).contains(v)) {
            Some((field, v)) => Err((field, format!("{v} m is outside {min}..={max} m"))),
            None => Ok(()),
        }
    }

    /// The sizes of [`bounds`].
    fn check_bounds(&self) -> Result<(), (String, String)> {
        let too_big = |f: &str, what: &str, got: f64, max: f64| {
            Err((
                f.to_string(),
                format!("{what} {got} exceeds the limit of {max}"),
            ))
        };
        let per_control = 1.0 / (self.control_rate_hz.get() * self.physics.dt.get());
        if per_control > bounds::MAX_STEPS_PER_CONTROL {
            let max = bounds::MAX_STEPS_PER_CONTROL as f64;
            return too_big(
                "physics.dt",
                "physics steps per control period",
                per_control as f64,
                max,
            );
        }
        let t = &self.training;
        let counts = [
            ("dlo.links", "links", self.dlo.links, bounds::MAX_LINKS),
            (
                "features.count",
                "features",
                self.features.count,
                bounds::MAX_FEATURES,
            ),
            (
                "physics.substeps",
                "substeps",
                self.physics.substeps,
                bounds::MAX_SUBSTEPS,
            ),
            (
                "physics.joint_iterations",
                "iterations",
                self.physics.joint_iterations,
                bounds::MAX_JOINT_ITERATIONS,
            ),
            (
                "training.neurons",
                "neurons",
                t.neurons,
                bounds::MAX_NEURONS,
            ),
            ("training.epochs", "epochs", t.epochs, bounds::MAX_EPOCHS),
            ("training.batch", "batch", t.batch, bounds::MAX_BATCH),
            (
                "training.kmeans_samples",
                "samples",
                t.kmeans_samples,
                bounds::MAX_KMEANS_SAMPLES,
            ),
            (
                "training.kmeans_restarts",
                "restarts",
                t.kmeans_restarts,
                bounds::MAX_KMEANS_ROUNDS,
            ),
            (
                "training.kmeans_iterations",
                "iterations",
                t.kmeans_iterations,
                bounds::MAX_KMEANS_ROUNDS,
            ),
        ];
        for (field, what, got, max) in counts {
            if got.get() > max {
                return too_big(field, what, got.get() as f64, max as f64);
            }
        }
        if self.other_rods.len() > bounds::MAX_OTHER_RODS {
            return too_big(
                "other_rods",
                "rods",
                self.other_rods.len() as f64,
                bounds::MAX_OTHER_RODS as f64,
            );
        }
        for (i, other) in self.other_rods.iter().enumerate() {
            if other.rod.links.get() > bounds::MAX_LINKS {
                return too_big(
                    &format!("other_rods[{i}].rod.links"),
                    "links",
                    other.rod.links.get() as f64,
                    bounds::MAX_LINKS as f64,
                );
            }
        }
        let pieces =
            super::multibody_pieces(self.dlo.links.get(), self.physics.multibody_links.get());
        let iterations = self.physics.joint_iterations.get() * pieces;
        if iterations > bounds::MAX_JOINT_ITERATIONS {
            return too_big(
                "physics.joint_iterations",
                &format!("iterations in all ({pieces} rope pieces)"),
                iterations as f64,
                bounds::MAX_JOINT_ITERATIONS as f64,
            );
        }
        let minutes = [
            ("collect.minutes", self.collect.minutes.get()),
            (
                "task.model_minutes",
                self.task.as_ref().map_or(0.0, |t| t.model_minutes.get()),
            ),
        ];
        for (field, got) in minutes {
            if got > bounds::MAX_MINUTES {
                return too_big(field, "minutes", got as f64, bounds::MAX_MINUTES as f64);
            }
            let values = self.dataset_values(got as f64);
            if values > bounds::MAX_DATASET_VALUES {
                return too_big(field, "data set values", values, bounds::MAX_DATASET_VALUES);
            }
        }
        let seconds = [
            ("settle_seconds", self.settle_seconds.get()),
            ("duration", self.duration.get()),
            (
                "task.duration",
                self.task.as_ref().map_or(0.0, |t| t.duration.get()),
            ),
        ];
        for (field, s) in seconds {
            if s > bounds::MAX_SECONDS {
                return too_big(field, "seconds", s as f64, bounds::MAX_SECONDS as f64);
            }
        }
        Ok(())
    }
}

impl Scene {
    /// Numbers held by `minutes` of this scene's data collection: per row the time, the
    /// episode, every gripper's pose and command components, and the `3 m` feature positions
    /// and velocities.
    pub(crate) fn dataset_values(&self, minutes: f64) -> f64 {
        let kinds = self.gripper_kinds();
        let grippers = gripper_kinds::pose_dim(&kinds) + gripper_kinds::command_dim(&kinds);
        let per_row = 2 + grippers + 6 * self.features.count.get();
        minutes * 60.0 * self.collect.sample_rate_hz.get() as f64 * per_row as f64
    }
}

impl DloSpec {
    /// Checks the rod on its own, as [`Scene::validate`] does for a scene's `dlo`;
    /// `held_at_both_ends` says whether a gripper holds the far end.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the `dlo.*` field.
    pub fn validate(&self, held_at_both_ends: bool) -> Result<(), SceneError> {
        self.check(held_at_both_ends).map_err(in_memory)
    }

    fn check(&self, held_at_both_ends: bool) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
        let d = self;
        let link_length = d.length.get() / d.links.get() as f32;
        // Links within a hairpin (`pi r`) of each other along the rope are kept out of contact
        // (`first_touching_apart`), so a link shorter than the rope is thick is fine; one
        // shorter than the radius resolves detail finer than the cross-section, which a rod
        // model does not describe, at the cost of more such pairs. The tolerance lets a link
        // that equals the radius in decimal through the rounding of `length / links`.
        if d.radius.get() > link_length * (1.0 + LINK_ROUNDING) {
            return bad(
                "dlo.radius",
                format!(
                    "radius {} m is longer than a link of {:.4} m ({} links over {} m): \
                     a link must be at least as long as the rope's radius",
                    d.radius.get(),
                    link_length,
                    d.links.get(),
                    d.length.get()
                ),
            );
        }
        if !norm(d.direction).is_finite() || norm(d.direction) < 1e-6 {
            return bad(
                "dlo.direction",
                "must be a non-zero vector of finite length".into(),
            );
        }
        match &d.shape {
            // A stretchable rod has the freedom along its length that an inextensible one
            // lacks when it is held straight at both ends.
            InitialShape::Straight
                if held_at_both_ends
                    && d.near_end != NearEnd::Free
                    && d.stretch == super::Stretch::Inextensible =>
            {
                return bad(
                    "dlo.shape",
                    "a straight, inextensible DLO held at both ends starts taut and singular; \
                     use Arc(..), give it a `stretch` or remove the gripper"
                        .into(),
                );
            }
            &InitialShape::Arc { bend_deg, bulge } => {
                if bend_deg.get() > 360.0 {
                    return bad(
                        "dlo.shape",
                        format!("bend_deg must be <= 360, got {}", bend_deg.get()),
                    );
                }
                across_direction(d.direction, bulge, "bulge")?;
            }
            &InitialShape::Helix { towards, .. } => {
                across_direction(d.direction, towards, "towards")?;
            }
            InitialShape::Polyline(points) => {
                let mut corner = d.fixed_end;
                if points.is_empty() {
                    return bad("dlo.shape", "a polyline needs at least one point".into());
                }
                if points.len() > bounds::MAX_POLYLINE_POINTS {
                    return bad(
                        "dlo.shape",
                        format!(
                            "{} polyline points exceed the limit of {}",
                            points.len(),
                            bounds::MAX_POLYLINE_POINTS
                        ),
                    );
                }
                for (i, p) in points.iter().enumerate() {
                    let piece = [p[0] - corner[0], p[1] - corner[1], p[2] - corner[2]];
                    if norm(piece) < 1e-6 {
                        return bad(
                            "dlo.shape",
                            format!("polyline point {i} repeats the point before it"),
                        );
                    }
                    corner = *p;
                }
                if !d.rest_arc_length.is_empty() {
                    check_rest_arc_length(d, points.len())?;
                }
            }
            InitialShape::Straight => {}
        }
        if !d.rest_arc_length.is_empty() && !matches!(d.shape, InitialShape::Polyline(_)) {
            return bad(
                "dlo.rest_arc_length",
                "gives the rest arc length of a Polyline's points: the shape is not one".into(),
            );
        }
        // A curve must not start inside itself: Rapier would push the overlapping links apart
        // in the first step, or, without self-collision, leave them inside each other. Links
        // too close along the rope to touch (a thick rope's nearest neighbours) never collide.
        let apart = super::curve::first_touching_apart(d.radius.get(), link_length);
        if let Some((i, j, gap)) =
            super::curve::joint_points(d).and_then(|p| super::curve::closest_links(&p, apart))
            && gap < 2.0 * d.radius.get()
        {
            return bad(
                "dlo.shape",
                format!(
                    "the shape passes through itself: links {i} and {j} start {:.1} mm apart, \
                     closer than the rope's diameter ({:.1} mm)",
                    gap * 1e3,
                    2e3 * d.radius.get()
                ),
            );
        }
        Ok(())
    }
}

/// Refuses a shape's side vector `name` that is parallel to the rope's direction (it then picks
/// no side).
fn across_direction(direction: Vec3, side: Vec3, name: &str) -> Result<(), (String, String)> {
    let dir = normalize(direction);
    let along = dot(side, dir);
    let off = [
        side[0] - along * dir[0],
        side[1] - along * dir[1],
        side[2] - along * dir[2],
    ];
    if norm(off) < 1e-6 {
        return Err((
            "dlo.shape".into(),
            format!("`{name}` must not be parallel to dlo.direction"),
        ));
    }
    Ok(())
}

/// `dlo.rest_arc_length` of a polyline of `points` points: one increasing, positive arc length
/// per point, on an extensible rope.
fn check_rest_arc_length(d: &DloSpec, points: usize) -> Result<(), (String, String)> {
    let field = "dlo.rest_arc_length".to_string();
    let rest = &d.rest_arc_length;
    if rest.len() != points {
        return Err((
            field,
            format!("{} arc lengths for {points} polyline points", rest.len()),
        ));
    }
    let mut before = 0.0;
    for (i, &s) in rest.iter().enumerate() {
        if !(s.is_finite() && s > before) {
            return Err((
                field,
                format!(
                    "arc length {i} ({s} m) must be finite and above the one before it ({before} m)"
                ),
            ));
        }
        before = s;
    }
    if matches!(d.stretch, super::Stretch::Inextensible) {
        return Err((
            field,
            "an inextensible rope cannot start stretched: give it a `stretch`".into(),
        ));
    }
    Ok(())
}
