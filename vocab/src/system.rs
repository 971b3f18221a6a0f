//! What a system is, apart from its geometry: its fluid model, its base frame and the metadata
//! shared by the spec parser, the emitted code (`Geometry::info`, the generated registry), the
//! run-time tape geometry of a spec file and the command line.
//!
//! [`SystemMeta`] has no shape dimension in its type, so a list of systems of different
//! dimensions can hold it; [`SystemInfo`] is the fixed-dimension part that a geometry's `info`
//! returns, and [`SystemMeta::describes`] checks that the two agree.

use std::fmt;

/// The fluid model a system was derived for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fluid {
    /// Drag-dominated (resistive force theory): the metric is the drag metric D.
    Viscous,
    /// Inertia-dominated (potential flow): the metric is the reduced mass metric M.
    Perfect,
    /// A hand-written or closed-form test geometry.
    Synthetic,
}

impl Fluid {
    /// `"viscous"`, `"perfect"` or `"synthetic"`: a spec's `fluid.model` for the first two.
    pub const fn name(self) -> &'static str {
        match self {
            Fluid::Viscous => "viscous",
            Fluid::Perfect => "perfect",
            Fluid::Synthetic => "synthetic",
        }
    }
}

/// Which body frame a swimmer's pose (x, y, θ) and its local connection refer to; see
/// `docs/physics.md` §1.3.
///
/// A spec's `body.base_frame` names it: one of the strings [`BaseFrame::NAMES`] or a link index
/// `1..=N` as an integer. [`BaseFrame::from_name`] and [`BaseFrame::from_index`] are what the
/// spec validator accepts, and [`BaseFrame::parse`] reads the [`fmt::Display`] form back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaseFrame {
    /// The middle link's centre and axis for an odd number of links; for an even number the
    /// middle joint, with the axis bisecting the two middle links.
    Center,
    /// Link 1 (the tail).
    Tail,
    /// Link N (the head).
    Head,
    /// Link k, counted from 1 at the tail.
    Link(usize),
    /// The length-weighted mean of the link centres and of the link angles.
    ComMean,
}

impl BaseFrame {
    /// The named frames, as a spec writes them (every frame but [`BaseFrame::Link`]).
    pub const NAMES: [&'static str; 4] = ["center", "tail", "head", "com-mean"];

    /// The frame a spec's string `base_frame` names: exactly one of [`BaseFrame::NAMES`]
    /// (case-sensitive, no synonyms); anything else is `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "center" => Some(Self::Center),
            "tail" => Some(Self::Tail),
            "head" => Some(Self::Head),
            "com-mean" => Some(Self::ComMean),
            _ => None,
        }
    }

    /// The frame a spec's integer `base_frame` names in a chain of `links` links: link `k` for
    /// `1 <= k <= links`, else `None`.
    pub fn from_index(k: i64, links: usize) -> Option<Self> {
        usize::try_from(k)
            .ok()
            .filter(|k| (1..=links).contains(k))
            .map(Self::Link)
    }

    /// Read the [`fmt::Display`] form back, for a chain of `links` links: a name of
    /// [`BaseFrame::NAMES`] or a link index `1..=links` in decimal. Accepts exactly the frames
    /// the spec validator accepts (a name as a TOML string, an index as a TOML integer).
    pub fn parse(s: &str, links: usize) -> Option<Self> {
        Self::from_name(s).or_else(|| Self::from_index(s.parse().ok()?, links))
    }
}

impl fmt::Display for BaseFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Center => f.write_str("center"),
            Self::Tail => f.write_str("tail"),
            Self::Head => f.write_str("head"),
            Self::ComMean => f.write_str("com-mean"),
            Self::Link(k) => write!(f, "{k}"),
        }
    }
}

/// Static facts about a system of shape dimension `N`, as a geometry's `info` returns them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SystemInfo<const N: usize> {
    /// The spec's name, e.g. `three_link_perfect`.
    pub name: &'static str,
    /// Number of links (`N + 1` for a swimmer; 0 for synthetic geometries).
    pub links: usize,
    /// Which fluid model.
    pub fluid: Fluid,
    /// Per-joint `[lo, hi]` limits, if the spec gives any.
    pub joint_limits: Option<[[f64; 2]; N]>,
}

/// Everything known about a system besides its geometry: name, body and fluid model, limits.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemMeta {
    /// The spec's name, e.g. `three_link_perfect`.
    pub name: String,
    /// Number of links (the shape dimension is one less).
    pub links: usize,
    /// Which fluid model the metric comes from.
    pub fluid: Fluid,
    /// Absolute link lengths, tail first; they sum to the total length.
    pub link_lengths: Vec<f64>,
    /// Ratio of semi-minor to semi-major axis of every elliptical link.
    pub aspect_ratio: f64,
    /// The frame the connection and the body pose refer to.
    pub base_frame: BaseFrame,
    /// One `[lo, hi]` per joint, if the spec gives limits.
    pub joint_limits: Option<Vec<[f64; 2]>>,
}

impl SystemMeta {
    /// The shape dimension: links − 1 (0 for a system without links).
    pub fn dim(&self) -> usize {
        self.links.saturating_sub(1)
    }

    /// The joint limits as a fixed-size array, or `None` without limits or when there are not
    /// exactly `N` of them.
    pub fn joint_limits_array<const N: usize>(&self) -> Option<[[f64; 2]; N]> {
        let v = self.joint_limits.as_ref()?;
        <[[f64; 2]; N]>::try_from(v.as_slice()).ok()
    }

    /// Whether a geometry's fixed-dimension [`SystemInfo`] describes this system: same name,
    /// number of links, fluid and joint limits.
    pub fn describes<const N: usize>(&self, info: &SystemInfo<N>) -> bool {
        self.name == info.name
            && self.links == info.links
            && self.fluid == info.fluid
            && self.joint_limits.as_deref() == info.joint_limits.as_ref().map(|l| l.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta() -> SystemMeta {
        SystemMeta {
            name: "s".into(),
            links: 3,
            fluid: Fluid::Perfect,
            link_lengths: vec![1.0 / 3.0; 3],
            aspect_ratio: 0.1,
            base_frame: BaseFrame::Center,
            joint_limits: Some(vec![[-1.0, 1.0], [-2.0, 2.0]]),
        }
    }

    #[test]
    fn base_frames_parse_and_print_as_in_specs() {
        for b in [
            BaseFrame::Center,
            BaseFrame::Tail,
            BaseFrame::Head,
            BaseFrame::ComMean,
            BaseFrame::Link(1),
            BaseFrame::Link(3),
        ] {
            assert_eq!(BaseFrame::parse(&b.to_string(), 3), Some(b));
        }
        for name in BaseFrame::NAMES {
            assert_eq!(
                BaseFrame::from_name(name).map(|b| b.to_string()),
                Some(name.into())
            );
        }
        for rejected in [
            "0", "4", "-1", "middle", "centre", "centered", "Center", "", "1.0",
        ] {
            assert_eq!(BaseFrame::parse(rejected, 3), None, "{rejected:?}");
        }
        assert_eq!(BaseFrame::from_index(0, 3), None);
        assert_eq!(BaseFrame::from_index(3, 3), Some(BaseFrame::Link(3)));
        assert_eq!(BaseFrame::from_index(i64::MIN, 3), None);
    }

    #[test]
    fn fluid_names_are_the_spec_models() {
        assert_eq!(Fluid::Viscous.name(), "viscous");
        assert_eq!(Fluid::Perfect.name(), "perfect");
        assert_eq!(Fluid::Synthetic.name(), "synthetic");
    }

    #[test]
    fn limits_convert_only_at_the_right_dimension() {
        let m = meta();
        assert_eq!(m.dim(), 2);
        assert_eq!(
            m.joint_limits_array::<2>(),
            Some([[-1.0, 1.0], [-2.0, 2.0]])
        );
        assert_eq!(m.joint_limits_array::<3>(), None);
    }

    #[test]
    fn describes_compares_every_shared_fact() {
        let m = meta();
        let info = SystemInfo::<2> {
            name: "s",
            links: 3,
            fluid: Fluid::Perfect,
            joint_limits: Some([[-1.0, 1.0], [-2.0, 2.0]]),
        };
        assert!(m.describes(&info));
        assert!(!m.describes(&SystemInfo { name: "t", ..info }));
        assert!(!m.describes(&SystemInfo { links: 4, ..info }));
        assert!(!m.describes(&SystemInfo {
            fluid: Fluid::Viscous,
            ..info
        }));
        assert!(!m.describes(&SystemInfo {
            joint_limits: None,
            ..info
        }));
    }
}
