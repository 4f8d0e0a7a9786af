//! The joints' bending and twisting springs: their stiffness and damping, the per-step re-centring
//! of their rest values on the torque of the springs' energy ([`Dlo::prepare_step`]) and the
//! second-order integration.

use super::*;

/// Sets rod joint `j`'s springs: bending and twisting about `rest` (the spring coordinates of
/// a straight rod, see [`Dlo::prepare_step`]), and an extensible rod's axial spring at zero
/// stretch.
pub(super) fn set_joint_springs(
    joint: &mut MultibodyJoint,
    c: &RodConstants,
    j: usize,
    rest: [f32; 3],
) {
    let (k_twist, k_bend) = c.joint_stiffness(j);
    joint.set_spring(3, k_twist, rest[0]);
    joint.set_spring(4, k_bend, rest[1]);
    joint.set_spring(5, k_bend, rest[2]);
    if let Some(k_axial) = c.joint_axial_stiffness(j) {
        joint.set_spring(0, k_axial, 0.0);
    }
}

/// The rest values that make a rod joint's springs, of stiffnesses `(k_twist, k_bend)`, exert
/// the torque of their energy `E = ½ θᵀ K θ` (`θ = log R`, `K = diag(k_twist, k_bend, k_bend)`
/// in the joint's frame), given the joint's accumulated coordinates `q`.
///
/// A spherical joint's velocity coordinates are its angular velocity `ω` in the parent's joint
/// frame (`Ṙ = [ω] R`), not `θ̇`: `ω = J(θ) θ̇` with `J` the left Jacobian of `SO(3)`. The
/// generalized force of `E` is therefore `−J(θ)⁻ᵀ K θ = −(Kθ + ½ θ × Kθ + β θ × (θ × Kθ))`,
/// `β = 1/a² − cot(a/2) / (2a)` for `a = |θ|` (1/12 at 0, 1/π² at π), where Rapier's spring
/// alone gives `−Kθ`. The missing terms vanish (exactly, as computed here) for an isotropic
/// `K` and for a joint that only bends or only twists, but where a rod is both twisted and
/// bent they turn part of the twisting moment into a bending one that no energy accounts for:
/// a rod under twist then buckles at the wrong load, by an error first order in the link
/// length. Rapier's force is `−k_i (q_i − rest_i)` per coordinate, so moving each rest by
/// `f_i / k_i` adds the missing `f`. They are explicit: next to the implicit `−Kθ`, which
/// takes the stiff modes down, their own stiffness, about `½ |k_twist − k_bend| |θ|`, stays
/// small for a rod's rigidities (by this estimate; ten simulated minutes of the free-motion
/// rope at `GJ` 3 and 10 times `EI` keep every invariant).
fn spring_rests(q: [f32; 6], log: Vector, (k_twist, k_bend): (f32, f32)) -> [f32; 3] {
    let k = Vector::new(k_twist, k_bend, k_bend);
    // `θ × Kθ` written so that it is exactly zero for isotropic springs: with
    // `Kθ = k_bend θ + (k_twist − k_bend) θₓ x̂`, it is `(k_twist − k_bend) θₓ (θ × x̂)`.
    let mixed = (k_twist - k_bend) * log.x * Vector::new(0.0, log.z, -log.y);
    let a = log.length();
    let beta = if a < 0.05 {
        1.0 / 12.0 + a * a / 720.0
    } else {
        // `(1 + cos a) / sin a = cot(a / 2)`: finite up to `a = pi`, the largest `log` gives.
        1.0 / (a * a) - 1.0 / (2.0 * a * (0.5 * a).tan())
    };
    let missing = -(0.5 * mixed + beta * log.cross(mixed));
    let rest = |i: usize| {
        let shift = if k[i] > 0.0 { missing[i] / k[i] } else { 0.0 };
        q[3 + i] - log[i] + shift
    };
    [rest(0), rest(1), rest(2)]
}

/// The length of one of Rapier's substeps under `params`, s: its `dt` split over its
/// `num_solver_iterations`.
pub fn substep_length(params: &IntegrationParameters) -> f32 {
    params.dt / params.num_solver_iterations.max(1) as f32
}

/// Turns the backward-Euler joint springs of the rod's one multibody, just re-centred, into
/// [`SpringIntegration::SecondOrder`] ones for the substeps of `params`.
///
/// Rapier solves `M Δv = h (f − k (q − rest) − k h v − d v⁺) − a Δv` for a DoF with spring
/// `k`, damping `d` and armature `a` over a substep `h`, with `v⁺ = v + Δv` (the `k h²`, `d h`
/// and `a` of the augmented mass). A damping of `c − k h` (`c` the rod's Kelvin-Voigt damping)
/// cancels the spring's `k h v⁺`; an armature of `α k h²` puts back `α k h Δv`; and the rest
/// moved by `−μ h δv`, with `δv` the last substep's velocity change, adds the memory. That
/// leaves `M Δv = h (f − k (q − rest + α h Δv + μ h δv) − c v⁺)`. Written every step, so a
/// change of `dt` between steps is followed; with several substeps `δv` is the last step's
/// change shared evenly between them.
fn make_springs_second_order(
    mb: &mut Multibody,
    c: &RodConstants,
    params: &IntegrationParameters,
    previous_velocities: &mut Vec<f32>,
) {
    let h = substep_length(params);
    let substeps = params.num_solver_iterations.max(1) as f32;
    let alpha = SpringIntegration::SECOND_ORDER_IMPLICIT_SHARE;
    let mu = SpringIntegration::SECOND_ORDER_MEMORY;
    if previous_velocities.len() != mb.ndofs() {
        // The first step (or a multibody rebuilt): no memory yet.
        previous_velocities.clear();
        previous_velocities.extend(mb.generalized_velocity().iter());
    }
    for j in 0..c.links {
        // Link 0 is the root; rod joint `j` moves link `j + 1`.
        let Some(link) = mb.link(j + 1) else {
            return;
        };
        let first_dof = link.assembly_id();
        let (k_twist, k_bend) = c.joint_stiffness(j);
        // An extensible joint's free coordinates are its stretch (axis 0), then its turn.
        let axial = c.joint_axial_stiffness(j).map(|k| (0, k));
        let springs = axial
            .into_iter()
            .chain([(3, k_twist), (4, k_bend), (5, k_bend)]);
        for (dof, (axis, k)) in (first_dof..).zip(springs) {
            let v = mb.generalized_velocity()[dof];
            let last_change = (v - previous_velocities[dof]) / substeps;
            previous_velocities[dof] = v;
            mb.damping_mut()[dof] = c.damping_time * k - k * h;
            mb.armature_mut()[dof] = alpha * k * h * h;
            let joint = &mut mb.link_mut(j + 1).expect("the link read above").joint;
            let (_, rest) = joint.spring(axis);
            joint.set_spring(axis, k, rest - mu * h * last_change);
        }
    }
}

/// Rapier 0.36 integrates a spherical joint's rotation as `exp(w dt) * R` in `f32` and never
/// renormalises it, so the quaternion's norm drifts (by about 1e-4 per simulated minute here)
/// and every link pose computed from it is scaled by the square of that norm: over an hour the
/// gripper weld gap triples. The joint's rotation has no public setter, so the joint is rebuilt
/// from the normalised rotation (its accumulated coordinates restart at `log R`, which the
/// springs are re-centred on anyway). Velocities live in the multibody, not the joint, and are
/// untouched.
fn renormalise_joint_rotation(joint: &mut MultibodyJoint) {
    let rotation = joint.joint_rot();
    if (rotation.length_squared() - 1.0).abs() <= 1e-6 {
        return;
    }
    // Free linear coordinates (a free root's position) are kept; locked ones are not coordinates.
    let locked = joint.data.locked_axes.bits();
    let mut displacement = [0.0; 6];
    let mut n = 0;
    for axis in 0..3 {
        if locked & (1 << axis) == 0 {
            displacement[n] = joint.coords()[axis];
            n += 1;
        }
    }
    let rotation = rotation.normalize().to_scaled_axis();
    displacement[n..n + 3].copy_from_slice(&rotation.to_array());
    let mut fresh = MultibodyJoint::new(joint.data, joint.kinematic);
    fresh.apply_displacement(&displacement[..n + 3]);
    *joint = fresh;
}

impl Dlo {
    /// Call once before every physics step of the pipeline's `params`: damps the links'
    /// velocities by the rod's `velocity_damping`, re-centres the joint springs on the true
    /// relative rotations (see the module docs) and, with [`SpringIntegration::SecondOrder`],
    /// turns them into second-order springs for this step's substeps. Allocates nothing after
    /// the first step.
    pub fn prepare_step(
        &mut self,
        multibodies: &mut MultibodyJointSet,
        params: &IntegrationParameters,
    ) {
        let c = self.constants;
        // Every link's twist is linear in its multibody's generalized velocities (the root's
        // own among them when it is free), so scaling them scales every link's velocity:
        // `v / (1 + c dt)`, the implicit step of `dv/dt = -c v`.
        let kept = 1.0 / (1.0 + c.velocity_damping * params.dt);
        for (k, range) in self.segments().enumerate() {
            let Some((mb, _)) =
                multibodies.get_mut(MultibodyJointHandle(self.links[range.start].0))
            else {
                continue;
            };
            if c.velocity_damping > 0.0 {
                mb.generalized_velocity_mut().scale_mut(kept);
            }
            let first_id = if k == 0 { 1 } else { 0 };
            if k > 0
                && let Some(root) = mb.link_mut(0)
            {
                renormalise_joint_rotation(&mut root.joint);
            }
            for j in range.clone().skip(usize::from(k > 0)) {
                let Some(link) = mb.link_mut(j - range.start + first_id) else {
                    return;
                };
                renormalise_joint_rotation(&mut link.joint);
                let log = link.joint.joint_rot().to_scaled_axis();
                let rest = spring_rests(link.joint.coords(), log, c.joint_stiffness(j));
                set_joint_springs(&mut link.joint, &c, j, rest);
            }
        }
        // One multibody (checked in `build`).
        if self.springs == SpringIntegration::SecondOrder
            && let Some((mb, _)) = multibodies.get_mut(MultibodyJointHandle(self.links[0].0))
        {
            make_springs_second_order(mb, &c, params, &mut self.previous_velocities);
        }
    }
}
