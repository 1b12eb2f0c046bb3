//! Fig. 4: the workspace covered by the reachable sets.

use crate::error::{PlotError, Result};
use crate::frame::{self, cm, Key, KeyKind, Marker};
use crate::paths::check_radius;
use crate::style::{COVERED, RIM, START};
use crate::{save, Figure, Options};
use hfm_core::analysis::Raster;
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::{Chain, State};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One panel of [`workspace_figure`]: a coverage raster and its starts.
#[derive(Debug, Clone)]
pub struct WorkspacePanel<'a> {
    /// The covered cells (e.g. `Coverage::raster` or one of `start_rasters`).
    pub raster: &'a Raster,
    /// The panel's label, e.g. `"a) start 0 deg"`; the coverage is appended.
    pub label: String,
    /// TCPs of the start configurations, m (see [`start_tcp`]).
    pub starts: Vec<[f64; 2]>,
    /// Pegs `(x, y, R)`, m, drawn to scale (none for a free chain).
    pub pegs: Vec<[f64; 3]>,
}

/// The data of [`workspace_figure`]: panels side by side.
#[derive(Debug, Clone, Copy)]
pub struct WorkspaceView<'a> {
    /// The panels, left to right.
    pub panels: &'a [WorkspacePanel<'a>],
}

/// The TCP of `start`, m.
pub fn start_tcp(chain: &Chain, start: &State) -> [f64; 2] {
    tcp(chain, &start.theta)
}

fn check(panel: &WorkspacePanel) -> Result<()> {
    let r = panel.raster;
    check_radius(r.radius)?;
    if r.size == 0 {
        return Err(PlotError::NoData {
            what: "workspace: raster of size 0",
        });
    }
    if r.cells.len() != r.size * r.size {
        return Err(PlotError::SizeMismatch {
            field: "raster.cells",
            got: r.cells.len(),
            expected: r.size * r.size,
        });
    }
    Ok(())
}

/// Draw one panel - its title with the coverage, the covered cells (filled)
/// in the disk, the rim, starts and motor axis - filling `area`. Call
/// [`crate::register_fonts`] first when drawing on your own area.
pub fn workspace_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &WorkspacePanel,
    opts: &Options,
) -> Result<()> {
    check(panel)?;
    let r = panel.raster;
    let title = format!("{}: coverage {:.1} %", panel.label, 100.0 * r.coverage());
    let body = frame::panel_title(area, &title)?;
    let mut c = frame::disk_chart(&body, r.radius, false)?;
    // Runs of covered cells per row, one rectangle each (cm).
    let cell = 100.0 * r.cell();
    let x0 = -100.0 * r.radius;
    let mut rects = Vec::new();
    for j in 0..r.size {
        let row = &r.cells[j * r.size..(j + 1) * r.size];
        let mut i = 0;
        while i < r.size {
            if !row[i] {
                i += 1;
                continue;
            }
            let a = i;
            while i < r.size && row[i] {
                i += 1;
            }
            let (mut xa, mut xb) = (x0 + a as f64 * cell, x0 + i as f64 * cell);
            if opts.mirror {
                (xa, xb) = (-xb, -xa);
            }
            let (ya, yb) = (x0 + j as f64 * cell, x0 + (j + 1) as f64 * cell);
            rects.push(Rectangle::new(
                [(xa, ya), (xb, yb)],
                COVERED.mix(0.85).filled(),
            ));
        }
    }
    c.draw_series(rects)?;
    frame::disk_decor(&mut c, 100.0 * r.radius)?;
    frame::pegs(&mut c, &panel.pegs, opts.mirror)?;
    frame::motor_axis(&mut c)?;
    for s in &panel.starts {
        frame::mark(&mut c, cm(*s, opts.mirror), Marker::Start, START.to_rgba())?;
    }
    Ok(())
}

impl Figure for WorkspaceView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (560 * self.panels.len().max(1) as u32, 680)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        if self.panels.is_empty() {
            return Err(PlotError::NoData {
                what: "workspace_figure: no panel",
            });
        }
        for p in self.panels {
            check(p)?;
        }
        let title = opts.title_or("Workspace covered by the first-cycle reachable sets");
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let r = self.panels[0].raster;
        let mut keys = vec![
            Key::new(
                format!("covered ({}x{} cells)", r.size, r.size),
                COVERED.mix(0.85),
                KeyKind::Cells,
            ),
            Key::new(
                format!(
                    "ideal workspace, R = {} cm",
                    frame::tick(&(100.0 * r.radius))
                ),
                RIM,
                KeyKind::Line(2),
            ),
            Key::new("start", START, KeyKind::Marker(Marker::Start)),
            Key::new("motor axis", BLACK, KeyKind::Motor),
        ];
        if self.panels.iter().any(|p| !p.pegs.is_empty()) {
            keys.push(Key::new("peg", crate::style::PEG, KeyKind::Cells));
        }
        let cells = frame::legend_footer(&body, &keys)?;
        let cols = cells.split_evenly((1, self.panels.len()));
        for (p, a) in self.panels.iter().zip(&cols) {
            workspace_panel(a, p, opts)?;
        }
        Ok(())
    }
}

/// Fig. 4: one panel per start set (side by side), the covered raster cells
/// filled in the ideal-workspace disk and the coverage in each panel's
/// title. Axes in cm, equal aspect.
pub fn workspace_figure(
    out: impl AsRef<Path>,
    panels: &[WorkspacePanel],
    opts: &Options,
) -> Result<()> {
    save(&WorkspaceView { panels }, out, opts)
}
