//! [`RodConstants`]: the discretised rod's physical constants, derived from its [`DloSpec`]
//! (the spring stiffnesses of the module's discretisation, masses and inertias).

use super::*;

/// Physical constants of the discretised rod, derived from a [`DloSpec`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodConstants {
    /// Number of links N.
    pub links: usize,
    /// Length of one link, m.
    pub link_length: f32,
    /// Total length, m.
    pub length: f32,
    /// Radius, m.
    pub radius: f32,
    /// Mass of one link, kg.
    pub link_mass: f32,
    /// Bending rigidity EI, N m^2.
    pub bending_rigidity: f32,
    /// Twisting rigidity GJ, N m^2.
    pub twisting_rigidity: f32,
    /// Axial rigidity EA, N; `None` for an inextensible rod.
    pub axial_rigidity: Option<f32>,
    /// Kelvin-Voigt relaxation time, s.
    pub damping_time: f32,
    /// Mass-proportional damping rate of the links' velocities, 1/s.
    pub velocity_damping: f32,
    /// Whether the near end is pinned ([`NearEnd::Pinned`]): the clamp's joint has no springs.
    pub pinned: bool,
}

impl RodConstants {
    /// A link's mass and its inertia as a solid cylinder about its own axis (x) and across it.
    pub fn link_mass_properties(&self) -> MassProperties {
        let (m, r, l) = (self.link_mass, self.radius, self.link_length);
        let inertia_axis = 0.5 * m * r * r;
        let inertia_perp = m * (3.0 * r * r + l * l) / 12.0;
        MassProperties::new(
            Vector::ZERO,
            m,
            Vector::new(inertia_axis, inertia_perp, inertia_perp),
        )
    }

    /// Derives the constants of the discretised rod.
    pub fn from_spec(spec: &DloSpec) -> Self {
        let links = spec.links.get();
        let length = spec.length.get();
        let radius = spec.radius.get();
        let total_mass = match spec.mass {
            Mass::LinearDensity(rho) => rho.get() * length,
            Mass::Total(m) => m.get(),
        };
        let (bending_rigidity, twisting_rigidity) = match spec.stiffness {
            Stiffness::Rigidities { bending, twisting } => (bending.get(), twisting.get()),
            Stiffness::Moduli { young, shear } => {
                let i = std::f32::consts::PI * radius.powi(4) / 4.0;
                (young.get() * i, shear.get() * 2.0 * i)
            }
        };
        let axial_rigidity = match spec.stretch {
            Stretch::Inextensible => None,
            // E A = E I (A / I) with A / I = 4 / r^2 for a solid round section.
            Stretch::Section => Some(4.0 * bending_rigidity / (radius * radius)),
            Stretch::AxialRigidity(ea) => Some(ea.get()),
        };
        RodConstants {
            links,
            link_length: length / links as f32,
            length,
            radius,
            link_mass: total_mass / links as f32,
            bending_rigidity,
            twisting_rigidity,
            axial_rigidity,
            damping_time: spec.damping_time.get(),
            velocity_damping: spec.velocity_damping.get(),
            pinned: spec.near_end == NearEnd::Pinned,
        }
    }

    /// Angular spring stiffness of joint `j` (0 = the clamp at the fixed end) as
    /// `(twist, bend)` in N m / rad; none at a pinned clamp.
    pub fn joint_stiffness(&self, j: usize) -> (f32, f32) {
        if j == 0 && self.pinned {
            return (0.0, 0.0);
        }
        let span = self.joint_span(j);
        (self.twisting_rigidity / span, self.bending_rigidity / span)
    }

    /// Axial spring stiffness of joint `j` in N/m, `EA / span` with the span of
    /// [`RodConstants::joint_stiffness`]: each joint stretches for the rod between the two
    /// lumped masses it joins, so a rod hanging under its own weight stretches exactly
    /// `W L / 2 EA`. `None` for an inextensible rod.
    pub fn joint_axial_stiffness(&self, j: usize) -> Option<f32> {
        self.axial_rigidity.map(|ea| ea / self.joint_span(j))
    }

    /// Whether the rod's joints stretch.
    pub fn is_extensible(&self) -> bool {
        self.axial_rigidity.is_some()
    }

    /// The length of rod joint `j` stands for: a link between two link centres, half a link
    /// from the clamp (the fixed end) to the first centre.
    fn joint_span(&self, j: usize) -> f32 {
        (if j == 0 { 0.5 } else { 1.0 }) * self.link_length
    }
}
