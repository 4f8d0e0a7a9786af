//! The rod: its size, mass, stiffness, damping and initial shape.

use super::{Count, NonNegative, Positive, Vec3};
use serde::{Deserialize, Serialize};

/// How heavy the DLO is.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Mass {
    /// Mass per unit length in kg/m.
    LinearDensity(Positive),
    /// Mass of the whole DLO in kg.
    Total(Positive),
}

/// How stiff the DLO is against bending and twisting.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Stiffness {
    /// Material moduli in Pa; the section is the DLO's circular cross-section
    /// (`I = pi r^4 / 4`, `J = pi r^4 / 2`).
    Moduli {
        /// Young's modulus E.
        young: Positive,
        /// Shear modulus G.
        shear: Positive,
    },
    /// Section rigidities directly, in N m^2.
    Rigidities {
        /// Bending rigidity EI.
        bending: Positive,
        /// Twisting rigidity GJ.
        twisting: Positive,
    },
}

/// How the DLO stretches along its axis.
///
/// An inextensible rod is a chain of links of fixed length: pulled past its length by a
/// kinematic gripper it cannot give, and its weld to the gripper opens. An extensible rod's
/// joints each have a free axial coordinate with an implicit spring of stiffness `E A / span`
/// (the span a joint stands for, as for bending), so its tension is `E A` times its strain.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Stretch {
    /// Links of fixed length joined end to end (the paper's chain).
    #[default]
    Inextensible,
    /// The axial rigidity of a solid round section of the stiffness's material: `E A` with
    /// `E` from `Stiffness::Moduli`, or `E = EI / I` from `Stiffness::Rigidities` (`A = pi
    /// r^2`, `I = pi r^4 / 4`, so `E A = 4 EI / r^2`). A real cable of strands or with a soft
    /// jacket bends more easily than a solid rod of the same axial rigidity, so this is the
    /// least axial rigidity consistent with its bending: a stretchier cable than most.
    Section,
    /// The axial rigidity `E A` directly, in N (e.g. a copper-cored cable's, tens of kN).
    AxialRigidity(Positive),
}

impl Stretch {
    /// Whether this is the default, [`Stretch::Inextensible`] (an inextensible rope's
    /// description, and its provenance fingerprint, leave the field out).
    pub fn is_inextensible(&self) -> bool {
        *self == Stretch::Inextensible
    }
}

/// The DLO's shape at the start, before it settles.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum InitialShape {
    /// Straight along the fixed end's direction. Only allowed without a second gripper:
    /// a straight rope held at both ends is taut and its Jacobian is singular.
    Straight,
    /// A planar circular arc whose chord runs along `direction` and which bulges towards
    /// `bulge` (e.g. `(0, 0, -1)` for a rope sagging between its ends). The tangent turns by
    /// `bend_deg` from end to end; the slack this leaves (the chord is shorter than the DLO)
    /// keeps the start away from the taut, singular configuration.
    Arc {
        /// Total turning angle of the tangent, in degrees (0 < bend <= 360).
        bend_deg: Positive,
        /// The side the arc bulges towards (any vector not parallel to `direction`).
        bulge: Vec3,
    },
    /// A helix whose axis runs along `direction`, `radius` from the fixed end towards
    /// `towards`: the rope winds about the axis (right-handed about `direction`), advancing
    /// `pitch` along it per turn, for as many turns as its length makes. A coil, e.g. to drop
    /// onto a table; the turns must be at least a diameter apart (`pitch`), or the rope would
    /// start inside itself.
    Helix {
        /// Radius of the helix (of the centreline), m.
        radius: Positive,
        /// Advance along `direction` per turn, m.
        pitch: Positive,
        /// The side of the fixed end the axis lies on (any vector not parallel to
        /// `direction`).
        towards: Vec3,
    },
    /// Through the given points in order, from `fixed_end` (not listed), in straight pieces
    /// whose corners the links cut; past the last point the rope goes on along the last
    /// piece. E.g. a rope draped over a cylinder, a knot's curve, or a shape measured on a
    /// real rope. `direction` is not used.
    Polyline(Vec<Vec3>),
}

/// How the near end (at `fixed_end`, arc length 0) is held when no `near_gripper` holds it.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
pub enum NearEnd {
    /// Clamped in place, position and direction (the paper's).
    #[default]
    Clamped,
    /// Free: the rope lies, slides or hangs as it will. The end carries the multibody's root,
    /// a body of one link's mass at the end point, without a collider of its own (the first
    /// link's capsule covers it).
    Free,
    /// Pinned: held at its point and free to turn about every axis, a ball joint (a cable
    /// hanging from a hook). The clamp's bending and twisting springs are left out.
    Pinned,
}

impl NearEnd {
    /// Whether this is the default, [`NearEnd::Clamped`] (a clamped rope's description, and its
    /// provenance fingerprint, leave the field out).
    pub fn is_clamped(&self) -> bool {
        *self == NearEnd::Clamped
    }
}

/// The deformable linear object.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DloSpec {
    /// Number of capsule links.
    pub links: Count,
    /// Total length in m.
    pub length: Positive,
    /// Radius of the cross-section in m.
    pub radius: Positive,
    /// Mass.
    pub mass: Mass,
    /// Bending and twisting stiffness.
    pub stiffness: Stiffness,
    /// Axial stiffness: inextensible (the default) or stretching with an axial rigidity.
    #[serde(skip_serializing_if = "Stretch::is_inextensible")]
    pub stretch: Stretch,
    /// Kelvin-Voigt relaxation time in s: each joint's damping is this times its stiffness,
    /// so damping scales with the material, not with the discretisation.
    pub damping_time: NonNegative,
    /// Damping of the rod's motion in the world, 1/s (0, the default: none): each step every
    /// link's velocity and turn rate are divided by `1 + c dt`, the drag of a viscous medium
    /// in proportion to mass (Rayleigh's mass-proportional damping). Where `damping_time`
    /// damps the rod's deformation, and its faster modes the more, this damps every mode at
    /// the one rate `c / 2`, rigid motion too: a quasi-static run's way to settle.
    #[serde(skip_serializing_if = "NonNegative::is_zero")]
    pub velocity_damping: NonNegative,
    /// Coulomb friction coefficient of the DLO's surface.
    pub friction: NonNegative,
    /// Where the fixed end is held (or, with `near_end: Free`, where it starts).
    pub fixed_end: Vec3,
    /// How the near end is held without a near gripper: clamped (the default) or free.
    #[serde(skip_serializing_if = "NearEnd::is_clamped")]
    pub near_end: NearEnd,
    /// Direction from the fixed end towards the far end: the chord of an `Arc`, the tangent of
    /// a `Straight` DLO (normalised on load).
    pub direction: Vec3,
    /// Initial shape.
    pub shape: InitialShape,
    /// For a `Polyline` shape, the unstretched arc length from `fixed_end` to each of its
    /// points, m (empty, the default: the rope starts unstretched along the polyline). The
    /// rope starts stretched between them, each link where its rest arc lands on the
    /// polyline: a cable already hanging in equilibrium rather than one that stretches the
    /// moment it is released. Needs an extensible rope (`stretch`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub rest_arc_length: Vec<f32>,
}

impl Default for DloSpec {
    fn default() -> Self {
        DloSpec {
            links: Count::lit(20),
            length: Positive::lit(0.5),
            radius: Positive::lit(0.005),
            mass: Mass::Total(Positive::lit(0.047)),
            stiffness: Stiffness::Rigidities {
                bending: Positive::lit(0.01),
                twisting: Positive::lit(0.008),
            },
            stretch: Stretch::Inextensible,
            damping_time: NonNegative::lit(0.02),
            velocity_damping: NonNegative::lit(0.0),
            friction: NonNegative::lit(0.5),
            fixed_end: [0.0, 0.0, 0.3],
            near_end: NearEnd::Clamped,
            direction: [1.0, 0.0, 0.0],
            shape: InitialShape::Arc {
                bend_deg: Positive::lit(60.0),
                bulge: [0.0, 0.0, -1.0],
            },
            rest_arc_length: Vec::new(),
        }
    }
}

/// How the far end (arc length = the length) of one of the scene's [`OtherRod`]s is held.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
pub enum FarEnd {
    /// Free (the default).
    #[default]
    Free,
    /// Pinned where it starts: the point held, free to turn about every axis (a nail at the
    /// tip).
    Pinned,
    /// Clamped where it starts, position and direction: welded to a body that never moves.
    Clamped,
}

/// A further rod beside the scene's DLO: built as `dlo` is, held at its ends as it says, never
/// by a controlled gripper and without feature points. It touches the DLO, the obstacles and
/// the other rods with the mean of the two friction coefficients (Rapier's rule), and itself
/// when `physics.self_collision` is on. Two ropes crossing, a rope over a taut cable, several
/// rods side by side.
///
/// ```
/// use rapier_dlo::scene::{FarEnd, Scene};
/// let scene = Scene::from_ron_str(
///     "inline.ron",
///     "(other_rods: [(rod: (fixed_end: (0.2, -0.2, 0.1), direction: (0, 1, 0), near_end: Pinned), far_end: Pinned)])",
/// )
/// .unwrap();
/// assert_eq!(scene.other_rods[0].far_end, FarEnd::Pinned);
/// ```
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OtherRod {
    /// The rod, with the fields of `dlo`; its `near_end` holds the end at its `fixed_end`.
    pub rod: DloSpec,
    /// How the far end is held (default `Free`).
    pub far_end: FarEnd,
    /// A prescribed motion of a `Clamped` far end (none by default: the clamp stays where it
    /// starts).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drive: Option<EndDrive>,
    /// Constant forces on the rod's ends (none by default), as the scene's `loads` on the
    /// DLO: on a free end, or on a driven end along the direction it slides.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<super::EndLoad>,
}

/// A clamped end moved by a script: its displacement and rotation at given times, from where
/// it starts, both in world axes and straight between keyframes (the rotation vector
/// interpolated component by component), still after the last.
///
/// ```
/// use rapier_dlo::scene::Scene;
/// // A rod along x, its far end turned half a turn about x in 2 s and free to slide along x.
/// let scene = Scene::from_ron_str(
///     "inline.ron",
///     "(other_rods: [(rod: (fixed_end: (0, 0.3, 0.2), near_end: Clamped), far_end: Clamped,
///       drive: Some((keyframes: [(0.0, (0, 0, 0), (0, 0, 0)), (2.0, (0, 0, 0), (3.14159, 0, 0))],
///                    slides_along: Some((1, 0, 0)))))])",
/// )
/// .unwrap();
/// assert_eq!(scene.other_rods[0].drive.as_ref().unwrap().keyframes.len(), 2);
/// ```
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EndDrive {
    /// `(time s, displacement m, rotation vector rad)`, times from 0 and increasing, the first
    /// keyframe at time 0 with no displacement or rotation.
    pub keyframes: Vec<(f32, Vec3, Vec3)>,
    /// A direction (world axes at the start, turning with the clamp) along which the end is
    /// not held but slides freely, a carriage on a rail; the keyframes may then neither move
    /// the end along it nor turn it about any other axis (default `None`: held every way).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slides_along: Option<Vec3>,
}
