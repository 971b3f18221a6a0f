//! What a system is, apart from its geometry: the one metadata type shared by the generated
//! registry of bundled swimmers, the run-time tape geometry of a spec file and the command line.
//!
//! [`SystemMeta`] has no shape dimension in its type, so a list of systems of different
//! dimensions can hold it; [`SystemInfo`] is the fixed-dimension part that
//! [`crate::Geometry::info`] returns, and [`SystemMeta::describes`] checks that the two agree.

use crate::geometry::{Fluid, SystemInfo};

/// Which body frame a swimmer's pose (x, y, θ) and its local connection refer to.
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
    /// Parse a spec's `base_frame` value: `"center"`, `"tail"`, `"head"`, `"com-mean"` or a link
    /// index from 1 as text. Anything else is `None`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "center" | "centre" | "centered" => Some(Self::Center),
            "tail" => Some(Self::Tail),
            "head" => Some(Self::Head),
            "com-mean" => Some(Self::ComMean),
            other => other
                .parse::<usize>()
                .ok()
                .filter(|&k| k >= 1)
                .map(Self::Link),
        }
    }
}

impl std::fmt::Display for BaseFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Center => f.write_str("center"),
            Self::Tail => f.write_str("tail"),
            Self::Head => f.write_str("head"),
            Self::ComMean => f.write_str("com-mean"),
            Self::Link(k) => write!(f, "{k}"),
        }
    }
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
            BaseFrame::Link(2),
        ] {
            assert_eq!(BaseFrame::parse(&b.to_string()), Some(b));
        }
        assert_eq!(BaseFrame::parse("0"), None);
        assert_eq!(BaseFrame::parse("middle"), None);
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
