//! Layout pieces shared by the figures: the title block, Cartesian charts
//! with an exact equal aspect, the ideal-workspace disk with its rings and
//! spokes (plotters has no polar axes), legends, a colour bar, clipping and
//! direction arrows.
//!
//! The figures use them as `frame::…`; they live in:
//!
//! | module | holds |
//! | --- | --- |
//! | `labels` | text styles, tick labels and tick steps |
//! | `heading` | the title block and panel titles |
//! | `axes` | chart types, Cartesian and degree charts |
//! | `disk` | the ideal-workspace disk and the motor axis |
//! | `marks` | markers at data points and direction arrows |
//! | `legends` | legend entries and layouts, the colour bar |
//! | `clip` | clipped, thinned polylines |

mod axes;
mod clip;
mod disk;
mod heading;
mod labels;
mod legends;
mod marks;

pub(crate) use axes::{chart, deg_chart, torque_chart, Axes, Chart};
pub(crate) use clip::polyline;
pub(crate) use disk::{cm, disk_chart, disk_decor, motor_axis, pegs, target_title};
pub(crate) use heading::{header, panel_title};
pub(crate) use labels::{nice_step, text, tick};
pub(crate) use legends::{colorbar, legend, legend_footer, Key, KeyKind};
pub(crate) use marks::{arrows, mark, Marker};
