//! The verdicts of a double-failure sweep at a glance: one pixel per pair
//! of channels, coloured by how the case ended, and an index whose links
//! (`recording://` entity paths) select each case's traces.
//!
//! | entity | archetype |
//! |---|---|
//! | `pairs/matrix` | Image (RGB, channels × channels, symmetric) |
//! | `pairs/index` | TextDocument (markdown): legend, then every pair with a link to its run |

use rerun::{Image, MediaType, RecordingStream, TextDocument};

use crate::error::RerunError;

/// The entity of the matrix image.
pub const MATRIX: &str = "pairs/matrix";
/// The entity of the index document.
pub const INDEX: &str = "pairs/index";

/// How one pair ended, as the matrix colours it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellVerdict {
    /// Levitated, and the analyses agree.
    Levitated,
    /// Landed, struck the rail or diverged, and the analyses agree.
    CameDown,
    /// The analyses and the simulation disagree.
    Disagree,
}

impl CellVerdict {
    /// RGB: green, dark red, magenta (the healthy/failed colours of the
    /// magnets, and a colour nothing else uses).
    fn rgb(self) -> [u8; 3] {
        match self {
            CellVerdict::Levitated => [46, 160, 67],
            CellVerdict::CameDown => [150, 30, 30],
            CellVerdict::Disagree => [220, 0, 220],
        }
    }

    fn name(self) -> &'static str {
        match self {
            CellVerdict::Levitated => "levitated",
            CellVerdict::CameDown => "came down",
            CellVerdict::Disagree => "DISAGREE",
        }
    }
}

/// One pair: its verdict, the label a user reads and the entity prefix its
/// run was logged under.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub verdict: CellVerdict,
    pub label: String,
    pub prefix: String,
}

/// A symmetric matrix of pairs of channels.
#[derive(Debug, Clone, PartialEq)]
pub struct VerdictMatrix {
    /// What the matrix shows, e.g. `double magnet failures: magnet open`.
    pub title: String,
    /// The channels, in row order.
    pub channels: Vec<String>,
    /// Row-major, `channels² ` cells; `None` on the diagonal and for pairs
    /// not swept.
    pub cells: Vec<Option<Cell>>,
}

impl VerdictMatrix {
    /// The image bytes, RGB row-major; pairs not swept are black.
    pub fn rgb(&self) -> Vec<u8> {
        self.cells
            .iter()
            .flat_map(|c| c.as_ref().map_or([0, 0, 0], |c| c.verdict.rgb()))
            .collect()
    }

    /// The index: a legend, then each pair once (upper triangle), those
    /// that disagree first, then those that came down, then the rest.
    pub fn index_markdown(&self) -> String {
        let n = self.channels.len();
        let mut text = format!(
            "# {}\n\n{n} channels; pixel (row, column) is the pair of channels row and column \
             (rows top to bottom, columns left to right, in the order {first} .. {last}). \
             Green: levitated; dark red: came down; magenta: the analyses disagree. \
             Each link below selects the case's traces.\n",
            self.title,
            first = self.channels.first().map_or("", String::as_str),
            last = self.channels.last().map_or("", String::as_str),
        );
        for verdict in [
            CellVerdict::Disagree,
            CellVerdict::CameDown,
            CellVerdict::Levitated,
        ] {
            let cells: Vec<&Cell> = (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| i * n + j))
                .filter_map(|k| self.cells[k].as_ref())
                .filter(|c| c.verdict == verdict)
                .collect();
            if cells.is_empty() {
                continue;
            }
            text.push_str(&format!("\n## {} ({})\n\n", verdict.name(), cells.len()));
            for c in cells {
                text.push_str(&format!("- [{}](recording://{})\n", c.label, c.prefix));
            }
        }
        text
    }
}

/// Logs the matrix image and its index (static: they describe the sweep,
/// not a moment of it).
pub(crate) fn log(rec: &RecordingStream, m: &VerdictMatrix) -> Result<(), RerunError> {
    let n = m.channels.len() as u32;
    rec.log_static(MATRIX, &Image::from_rgb24(m.rgb(), [n, n]))?;
    rec.log_static(
        INDEX,
        &TextDocument::new(m.index_markdown()).with_media_type(MediaType::markdown()),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix() -> VerdictMatrix {
        let cell = |verdict, label: &str| {
            Some(Cell {
                verdict,
                label: label.into(),
                prefix: label.replace(' ', "_"),
            })
        };
        // Channels a, b, c: ab levitated, ac came down, bc disagrees.
        VerdictMatrix {
            title: "t".into(),
            channels: vec!["a".into(), "b".into(), "c".into()],
            cells: vec![
                None,
                cell(CellVerdict::Levitated, "a b"),
                cell(CellVerdict::CameDown, "a c"),
                cell(CellVerdict::Levitated, "a b"),
                None,
                cell(CellVerdict::Disagree, "b c"),
                cell(CellVerdict::CameDown, "a c"),
                cell(CellVerdict::Disagree, "b c"),
                None,
            ],
        }
    }

    #[test]
    fn pixels_follow_the_cells() {
        let rgb = matrix().rgb();
        assert_eq!(rgb.len(), 27);
        assert_eq!(&rgb[0..3], &[0, 0, 0], "the diagonal is black");
        assert_eq!(&rgb[3..6], &CellVerdict::Levitated.rgb());
        assert_eq!(&rgb[15..18], &CellVerdict::Disagree.rgb());
    }

    #[test]
    fn the_index_lists_each_pair_once_worst_first() {
        let md = matrix().index_markdown();
        let links: Vec<&str> = md.lines().filter(|l| l.starts_with("- [")).collect();
        assert_eq!(
            links,
            [
                "- [b c](recording://b_c)",
                "- [a c](recording://a_c)",
                "- [a b](recording://a_b)"
            ]
        );
    }
}
